// tograsp: the command users type. `tograsp --version` and `tograsp [<command>] --help` are
// answered from text that tograsp-cli printed at build time, so that they do not load
// LibTorch, PCL and OpenCV (0.9 s and 240 MB before any work); every other command line is
// handed, unchanged, to tograsp-cli, the executable beside this one (exec: same process, exit
// code and streams).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "tograsp_help.hpp"

namespace {

// The folder of this executable, from the kernel (argv[0] may be a bare name found in PATH).
std::string own_folder() {
  std::string buf(4096, '\0');
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buf.size()) return ".";
  buf.resize(static_cast<std::size_t>(n));
  const auto slash = buf.rfind('/');
  return slash == std::string::npos ? "." : buf.substr(0, slash);
}

// The help text of `tograsp [<words>] --help`, or null. With TOGRASP_MODELS set, tograsp-cli
// answers for a command: its help shows that folder as --models' default.
const char* command_help(int argc, char** argv) {
  if (argc < 2) return nullptr;
  const std::string_view last = argv[argc - 1];
  if (last != "--help" && last != "-h") return nullptr;
  std::string path;
  for (int i = 1; i < argc - 1; ++i) path.append(i > 1 ? " " : "").append(argv[i]);
  if (!path.empty() && std::getenv("TOGRASP_MODELS")) return nullptr;
  for (const auto& command : tograsp::kCommandHelp)
    if (path == command.path) return command.text;
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string_view(argv[1]) == "--version")
    return std::fputs(tograsp::kVersionText, stdout) < 0;
  if (const char* help = command_help(argc, argv)) return std::fputs(help, stdout) < 0;
  const std::string cli = own_folder() + "/tograsp-cli";
  execv(cli.c_str(), argv);
  std::fprintf(stderr, "tograsp: error: cannot run %s: %s (build it with scripts/build.sh)\n",
               cli.c_str(), std::strerror(errno));
  return 1;
}
