#include "runtime/process.hpp"

#include <sys/resource.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdio>

#include "runtime/buses_file.hpp"
#include "runtime/cli_checks.hpp"
#include "runtime/identity.hpp"
#include "runtime/lcm_url.hpp"

#include <glint/status_t.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <iostream>

namespace glint::runtime {

namespace {
// The stop watchdog: while Process::run's loop runs, SIGINT/SIGTERM also arms a 0.9 s timer; the
// loop checks the stop flag between messages, so a clean stop takes milliseconds, and only a
// handler stuck on one input (whatever it was) lets the timer fire: the process then says so and
// exits with code 3, so that a stop is honoured within 1 s whatever arrived. Off outside run():
// glint-launch takes its time to stop its children.
std::atomic<bool> g_watchdog_armed{false};
constexpr long kStopWatchdogUs = 900000;

void onStopWatchdog(int) {
  static const char kText[] = "glint: the process did not stop within 0.9 s of the signal (a handler is stuck): forced exit\n";
  (void)!::write(STDERR_FILENO, kText, sizeof(kText) - 1);
  ::_exit(3);
}

void onSignal(int) {
  Process::stopFlag() = true;
  if (g_watchdog_armed) {
    itimerval t{};
    t.it_value.tv_sec = kStopWatchdogUs / 1000000;
    t.it_value.tv_usec = kStopWatchdogUs % 1000000;
    ::setitimer(ITIMER_REAL, &t, nullptr);
  }
}
}  // namespace

std::atomic<bool>& Process::stopFlag() {
  static std::atomic<bool> flag{false};
  return flag;
}

int64_t wallClockMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void addCommonOptions(CLI::App& app, ProcessOptions& options, bool with_id) {
  app.add_option("--lcm-url", options.lcm_url,
                 "LCM URL (default: $LCM_DEFAULT_URL, else " + std::string(kDefaultLcmUrl) + ")");
  app.add_option("--onboard-url", options.onboard_urls,
                 "this aircraft's onboard bus (odometry, commands, blobs, images, relative poses, ranges; "
                 "docs/buses.md); none: everything on --lcm-url");
  app.add_option("--sim-url", options.sim_url, "the simulator's bus (truth; the simulated radios' ranges)");
  app.add_option("--link-url", options.link_urls,
                 "ID=URL: aircraft ID's link to the simulator (its odometry and commands when the simulator drives it "
                 "directly); an aircraft's process its own, the simulator every one");
  app.add_option("--telemetry-url", options.telemetry_url,
                 "the bus of what the aircraft tell the ground (heartbeats, pose summaries); none: the swarm bus");
  app.add_option("--command-url", options.command_url,
                 "the bus of what the ground tells the aircraft (the formation); none: the swarm bus");
  app.add_option("--buses-file", options.buses_path,
                 "a launched run's buses.json: every bus URL and the placement this process does not get from its "
                 "other options (an aircraft's process its own onboard bus and link; a ground tool every one)")
      ->check(CLI::ExistingFile);
  app.add_option("--bus-placement", options.bus_placement,
                 "which bus a channel base lives on, over the default table, e.g. ODOM=link,CMD_VEL=link")
      ->check([](const std::string& text) {
        try {
          BusPlacement::parse(text);
          return std::string();
        } catch (const std::exception& e) {
          return std::string(e.what());
        }
      });
  app.add_option("--log-level", options.log_level, "trace|debug|info|warn|error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--swarm-key", options.swarm_key_path,
                 "swarm key file (32+ random bytes, raw or hex): sign every message published, refuse unsigned, "
                 "badly signed and replayed ones");
  auto* identities = app.add_option("--identities", options.identities_dir,
                                    "a glint-keys folder: sign with this process's own key (keys/<name>.key), accept "
                                    "only what permissions.yaml lets each identity publish");
  app.add_option("--identity-key", options.identity_key_path, "this process's Ed25519 key (instead of the folder's)");
  app.add_option("--permissions", options.permissions_path, "the permissions file (instead of the folder's)");
  identities->excludes(app.get_option("--swarm-key"));
  app.get_option("--identity-key")->excludes(app.get_option("--swarm-key"));
  app.get_option("--permissions")->excludes(app.get_option("--swarm-key"));
  app.add_flag("--insecure", options.insecure,
               "run without a swarm key on a LAN (udpm ttl >= 1): anyone on it can then command and spoof");
  addFaultOptions(app, options.faults);
  if (with_id) app.add_option("--id", options.id, "agent id (>= 0)")->required()->check(cli::InRange(0, kMaxAgentId));
}

namespace {

// The URLs and placement a buses file gives where the command line gave none (the links: in
// busUrls, straight into its map).
ProcessOptions withBusesFile(ProcessOptions o, const BusesFile& f) {
  const auto fill = [](std::string& field, const std::string& from_file) {
    if (field.empty()) field = from_file;
  };
  fill(o.lcm_url, f.swarm);
  fill(o.sim_url, f.sim);
  fill(o.telemetry_url, f.telemetry);
  fill(o.command_url, f.command);
  fill(o.bus_placement, f.placement);
  if (o.onboard_urls.empty())
    for (const auto& [id, url] : f.onboard)
      if (o.id < 0 || id == o.id) o.onboard_urls.push_back(url);
  return o;
}

}  // namespace

BusUrls busUrls(const ProcessOptions& given) {
  const std::optional<BusesFile> file =
      given.buses_path.empty() ? std::nullopt : std::optional<BusesFile>(readBusesFile(given.buses_path, kMaxAgentId));
  const ProcessOptions options = file ? withBusesFile(given, *file) : given;
  BusUrls urls{resolveLcmUrl(options.lcm_url), options.onboard_urls, options.sim_url,
               BusPlacement::parse(options.bus_placement), {}, options.telemetry_url, options.command_url};
  for (const auto& item : options.link_urls) {
    const std::size_t eq = item.find('=');
    const std::optional<int> id = parseAircraftId(eq == std::string::npos ? "" : item.substr(0, eq), kMaxAgentId);
    if (!id)
      throw std::invalid_argument("--link-url " + item + ": not ID=URL with an aircraft id 0.." + std::to_string(kMaxAgentId));
    urls.links[*id] = item.substr(eq + 1);
  }
  if (file && options.link_urls.empty())
    for (const auto& [id, url] : file->link)
      if (options.id < 0 || id == options.id) urls.links[id] = url;
  return urls;
}

std::string channel(const std::string& base, int id) { return base + "_" + std::to_string(id); }

IdentityFiles identityFiles(const ProcessOptions& options, const std::string& sender_tag) {
  IdentityFiles files;
  if (!options.identities_dir.empty()) {
    files.key_path = options.identities_dir + "/keys/" + identityKeyFileName(sender_tag);
    files.permissions_path = options.identities_dir + "/permissions.yaml";
  }
  if (!options.identity_key_path.empty()) files.key_path = options.identity_key_path;
  if (!options.permissions_path.empty()) files.permissions_path = options.permissions_path;
  if (files.any() && (files.key_path.empty() || files.permissions_path.empty()))
    throw std::runtime_error("identities need both the key and the permissions (--identities DIR, or --identity-key "
                             "FILE with --permissions FILE)");
  return files;
}

std::string exactArg(double value) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", value);
  return buf;
}

std::string statusChannel(const std::string& process_name, int id) {
  std::string base = process_name.rfind("glint-", 0) == 0 ? process_name.substr(6) : process_name;
  std::transform(base.begin(), base.end(), base.begin(), [](unsigned char c) {
    return c == '-' ? '_' : static_cast<char>(std::toupper(c));
  });
  return "STATUS_" + base + "_" + (id < 0 ? std::string("ALL") : std::to_string(id));
}

Process::Process(std::string name, const ProcessOptions& options)
    : name_(std::move(name)), options_(options) {
  auto logger = spdlog::stderr_color_mt(name_ + (options_.id >= 0 ? "[" + std::to_string(options_.id) + "]" : ""));
  logger->set_pattern("%H:%M:%S.%e %^%l%$ %n: %v");
  logger->set_level(spdlog::level::from_str(options_.log_level));
  spdlog::set_default_logger(logger);

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGALRM, onStopWatchdog);

  const BusUrls urls = busUrls(options_);
  const std::string& url = urls.swarm;
  // Beyond this host nobody may command or spoof the swarm unless the operator said so.
  const std::string tag = senderTag(name_, options_.id);
  const IdentityFiles identity = identityFiles(options_, tag);
  std::vector<std::string> all{url, urls.sim};
  all.insert(all.end(), urls.onboard.begin(), urls.onboard.end());
  for (const auto& [id, link] : urls.links) all.push_back(link);
  for (const auto& u : all)
    if (options_.swarm_key_path.empty() && !identity.any() && !options_.insecure && u.rfind("udpm://", 0) == 0 &&
        udpmTtl(u) >= 1)
      throw std::runtime_error("unsigned messages on a LAN (ttl >= 1 in " + u +
                               "): give --swarm-key FILE or --identities DIR, or --insecure to run without them");
  // A log is one bus (a recording holds every bus's channels); live, the buses the options name.
  const bool several = !urls.onboard.empty() || !urls.sim.empty() || !urls.links.empty();
  bus_ = several && url.rfind("file://", 0) != 0 ? std::make_unique<LcmBus>(urls) : openBus(url);
  // Live: the counter starts at the wall clock's microseconds, so a restarted process goes on
  // above its last message; on a log it counts from 1, so a replay is the same every time.
  const uint64_t first_counter = bus_->isLog() ? 1 : static_cast<uint64_t>(wallClockMicros());
  if (!options_.swarm_key_path.empty()) {
    signing_ = installSigning(*bus_, SwarmKey::fromFile(options_.swarm_key_path), tag, first_counter);
  } else if (identity.any()) {
    auto permissions = std::make_shared<const Permissions>(Permissions::fromFile(identity.permissions_path));
    auto key = std::make_unique<IdentityKey>(IdentityKey::fromFile(identity.key_path));
    // A key that is not this identity's would sign messages every receiver refuses: say so now.
    const int index = permissions->find(tag);
    if (index < 0) throw std::runtime_error(identity.permissions_path + " has no identity " + tag);
    if (permissions->identity(static_cast<std::size_t>(index)).public_key != key->publicKey())
      throw std::runtime_error("the key " + identity.key_path + " is not " + tag + "'s in " + identity.permissions_path);
    signing_ = installSigning(*bus_, std::move(key), std::move(permissions), tag, first_counter);
  }
  if (options_.faults.any()) {
    faults_ = std::make_unique<FaultInjector>(options_.faults);
    bus_->setFaults(faults_.get());
    spdlog::warn("testing: injected faults on ({})", faultArgsText(options_.faults));
  }
  status_channel_ = statusChannel(name_, options_.id);
  start_wall_us_ = last_beat_wall_us_ = wallClockMicros();
  traffic_ = TrafficTable(start_wall_us_);
  bus_->addTimer(std::chrono::milliseconds(1000), [this] {
    publishHeartbeat(degraded_ ? status_t::STATE_DEGRADED : status_t::STATE_RUNNING);
  });
  spdlog::info("started on {}{}", url,
               signing_.signer ? std::string(identity.any() ? " (signed with its identity " : " (signed messages, sender ") +
                                     signing_.signer->senderTag() + ")"
                               : "");
}

Process::~Process() = default;

void Process::publishHeartbeat(int8_t state) {
  if (before_heartbeat_) {
    before_heartbeat_();
    if (state == status_t::STATE_RUNNING || state == status_t::STATE_DEGRADED)
      state = degraded_ ? status_t::STATE_DEGRADED : status_t::STATE_RUNNING;
  }
  const int64_t now_us = wallClockMicros();
  const auto& c = bus_->counters();
  const double period_s = std::max(1e-3, (now_us - last_beat_wall_us_) * 1e-6);
  status_t msg;
  msg.utime = now_us;
  msg.sender_id = options_.id;
  msg.process = name_;
  msg.state = state;
  msg.uptime_s = (now_us - start_wall_us_) * 1e-6;
  msg.last_message_utime = c.last_message_utime;
  msg.messages_received = c.received;
  msg.messages_published = c.published;
  msg.decode_errors = c.decode_errors;
  msg.rejected_inputs = c.rejected;
  msg.dropped = c.dropped;
  msg.receive_rate_hz = (c.received - last_received_) / period_s;
  msg.publish_rate_hz = (c.published - last_published_) / period_s;
  msg.detail = faults_ ? (detail_.empty() ? "" : detail_ + "; ") + faults_->summary() : detail_;
  // With identities the verifier's counts (a forged flood shows here as bad and over budget).
  if (signing_.verifier && !signing_.verifier->hasSwarmKey()) {
    const VerifierCounts& v = signing_.verifier->counts();
    msg.detail += (msg.detail.empty() ? "" : "; ") + std::string("identities: verified=") +
                  std::to_string(v.verifications) + " bad_signature=" + std::to_string(v.bad_signature) +
                  " unknown_sender=" + std::to_string(v.unknown_sender) + " not_permitted=" +
                  std::to_string(v.not_permitted) + " over_budget=" + std::to_string(v.over_budget);
  }
  traffic_.fill(bus_->sentPerChannel(), now_us, state == status_t::STATE_STOPPING, &msg);
  last_received_ = c.received;
  last_published_ = c.published;
  last_beat_wall_us_ = now_us;
  bus_->publish(status_channel_, msg);
}

int Process::run() {
  publishHeartbeat(status_t::STATE_STARTING);
  // The supervisor's watchdog (glint-launch, systemd): pinged from this loop, so it stops when
  // the loop hangs; on message time a replay has no supervisor to ping.
  if (notifier_.enabled() && !bus_->isLog()) {
    if (notifier_.watchdogUs() > 0) {
      const auto period = std::chrono::milliseconds(std::max<int64_t>(10, notifier_.watchdogUs() / 4000));
      bus_->addTimer(period, [this] { notifier_.send("WATCHDOG=1"); });
    }
    notifier_.send("READY=1\nSTATUS=" + name_ + " running");
  }
  g_watchdog_armed = true;
  const int status = bus_->run(&stopFlag());
  notifier_.send("STOPPING=1");
  g_watchdog_armed = false;
  const itimerval off{};
  ::setitimer(ITIMER_REAL, &off, nullptr);
  publishHeartbeat(status_t::STATE_STOPPING);
  const auto& c = bus_->counters();
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  const double cpu_s = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  const double uptime_s = (wallClockMicros() - start_wall_us_) * 1e-6;
  spdlog::info("stopped: received {}, published {}, decode errors {}, rejected {}, dropped {}, handler errors {}; "
               "cpu {:.2f} s in {:.1f} s ({:.1f} % of a core)",
               c.received, c.published, c.decode_errors, c.rejected, c.dropped, c.handler_errors, cpu_s, uptime_s,
               100.0 * cpu_s / std::max(uptime_s, 1e-3));
  if (faults_) spdlog::info("{}", faults_->summary());
  if (const VerifierCounts* v = signingCounts())
    spdlog::info("signing: {} signed, {} accepted, {} verified; refused {} unsigned, {} bad signature, {} replayed, {} "
                 "truncated, {} unknown sender, {} not permitted, {} over budget",
                 signing_.signer->signedCount(), v->accepted, v->verifications, v->unsigned_messages, v->bad_signature,
                 v->replayed, v->truncated, v->unknown_sender, v->not_permitted, v->over_budget);
  return status < 0 ? 1 : 0;
}

int processMain(const std::string& name, int argc, char** argv,
                const std::function<void(CLI::App&)>& add_options,
                const std::function<void(Process&)>& setup, bool with_id) {
  CLI::App app{name + " (glint)"};
  ProcessOptions options;
  addCommonOptions(app, options, with_id);
  if (add_options) add_options(app);
  if (const int code = cli::parse(app, argc, argv); code >= 0) return code;
  try {
    Process process(name, options);
    if (setup) setup(process);
    return process.run();
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace glint::runtime
