#pragma once
/// Paging of the List calls (ListSessions, ListJobs): one rule for the session store, the job
/// runner and the request check, so that what is refused and what is served agree.

#include <algorithm>

namespace modalfold::server {

/// The page a List call serves when it asks for 0 entries.
inline constexpr int kDefaultPageSize = 50;
/// The largest page asked for; the request check refuses more.
inline constexpr int kMaxPageSize = 1000;

/// The entries a List call serves for the page size it asked for.
inline int served_page_size(int asked) {
  return asked <= 0 ? kDefaultPageSize : std::min(asked, kMaxPageSize);
}

}  // namespace modalfold::server
