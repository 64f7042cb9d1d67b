#!/usr/bin/env python3
"""The longest functions of glint's C++ sources, by brace matching after a ')' (a lambda counts in
its enclosing function; comments and strings are blanked first).

  scripts/function_lengths.py [--max N] FOLDER...   prints the longest (N=15 rows, env N), and with
                                                     --max exits 1 when any function is longer."""
import re, sys, os
limit=None
args=sys.argv[1:]
if args[:1]==['--max']:
    limit=int(args[1]); args=args[2:]
def strip(src):
    out=[];i=0;n=len(src)
    while i<n:
        c=src[i]
        if src.startswith('//',i):
            j=src.find('\n',i); j=n if j<0 else j; out.append(' '*(j-i)); i=j
        elif src.startswith('/*',i):
            j=src.find('*/',i+2); j=n if j<0 else j+2; out.append(re.sub(r'[^\n]',' ',src[i:j])); i=j
        elif src.startswith('R"(',i):
            j=src.find(')"',i+3); j=n if j<0 else j+2; out.append(re.sub(r'[^\n]',' ',src[i:j])); i=j
        elif c in '"\'':
            j=i+1
            while j<n and src[j]!=c:
                j+= 2 if src[j]=='\\' else 1
            out.append(c+' '*(j-i-1)+c); i=j+1
        else: out.append(c); i+=1
    return ''.join(out)
res=[]
for root in args:
  for dp,dn,fn in os.walk(root):
    if '/build' in dp or '/.git' in dp: continue
    for f in fn:
      if not f.endswith(('.cpp','.hpp')): continue
      p=os.path.join(dp,f); s=strip(open(p,errors='replace').read())
      stack=[]  # entries: is_function
      infunc=None
      for m in re.finditer(r'[{}]',s):
        if m.group()=='{':
          pre=s[max(0,m.start()-200):m.start()]
          pre2=re.sub(r'\s+',' ',pre).rstrip()
          pre2=re.sub(r'(const|override|noexcept|final|mutable|->\s*[\w:<>,\s\*&]+)\s*$','',pre2).rstrip()
          pre2=re.sub(r'(const|override|noexcept|final)\s*$','',pre2).rstrip()
          isf = pre2.endswith(')') and not re.search(r'\b(if|for|while|switch|catch)\s*\([^;{}]*\)$',pre2)
          # constructor init lists: ') : x(y) {'
          if not isf and re.search(r'\)\s*$',pre2): isf=True
          if isf and infunc is None:
            infunc=(len(stack), s.count('\n',0,m.start())+1)
          stack.append(1)
        else:
          if stack: stack.pop()
          if infunc and len(stack)==infunc[0]:
            end=s.count('\n',0,m.start())+1
            # name: last identifier before '(' in the signature
            res.append((end-infunc[1]+1,p,infunc[1]))
            infunc=None
res.sort(reverse=True)
for r in res[:int(os.environ.get('N','15'))]: print(r[0],r[1]+':'+str(r[2]))
if limit is not None:
    over=[r for r in res if r[0]>limit]
    for r in over: print('too long (> %d lines): %s:%d (%d lines)'%(limit,r[1],r[2],r[0]), file=sys.stderr)
    sys.exit(1 if over else 0)
