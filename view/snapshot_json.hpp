// The snapshot as the JSON the page reads (GET /state, GET /events). Plain C++ on the model's
// structs; non-finite numbers become null, so the output is always valid JSON.
#pragma once

#include <string>

#include "view/swarm_view.hpp"

namespace glint::view {

// extra: a JSON object merged at the top level (the replay's position, the server's counters);
// empty for none.
// A Snapshot that is an update (full false) is written as one: see snapshot_json.cpp.
// observer >= 0: only that observer's estimates are listed (the others' summaries stay): what one
// page draws, a twentieth of the text for twenty aircraft. -1: every observer's.
std::string snapshotJson(const Snapshot& s, const std::string& extra_json = "", int observer = -1);

}  // namespace glint::view
