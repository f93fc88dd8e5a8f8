#pragma once
// Logging goes through spdlog's default logger, which init_logging points at stderr so that
// stdout stays free for machine-readable output.
#include <string>

namespace tograsp::core {

// Sets the global level: one of trace, debug, info, warn, error, off. Throws InputError
// naming --log-level otherwise.
void init_logging(const std::string& level);

}  // namespace tograsp::core
