#include "tograsp/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "tograsp/core/error.hpp"

namespace tograsp::core {

void init_logging(const std::string& level) {
  static const char* const kLevels[] = {"trace", "debug", "info", "warn", "error", "off"};
  bool known = false;
  for (const char* l : kLevels) known = known || level == l;
  if (!known) {
    throw InputError("--log-level", "'" + level + "'",
                     "one of trace, debug, info, warn, error, off");
  }
  auto logger = spdlog::stderr_color_mt("tograsp");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(level));
}

}  // namespace tograsp::core
