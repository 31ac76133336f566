#pragma once
/// docs/tradeoff.md (tables and commentary) and docs/tradeoff.png (error against wall time,
/// one series per preset, one panel per bending model and task) from a finished study.

#include <string>

#include "bench/tradeoff/tradeoff_study.h"
#include "core/common/status.h"

namespace modalfold::bench {

Status write_tradeoff_markdown(const Study& study, const std::string& path,
                               const std::string& plot_name);
Status write_tradeoff_plot(const Study& study, const std::string& path);

}  // namespace modalfold::bench
