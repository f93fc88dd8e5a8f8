// Replays fuzz inputs without libFuzzer (any compiler): replay TARGET FILE|DIR...; each file
// goes through readers.cpp's entry point once. CTest replays fuzz/corpus/<target> with it.
// Exits 1 when there is nothing to replay, or when an input named "ok-*" (a seed the reader
// must accept) is refused.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv);
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern int tograsp_fuzz_refused;

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s TARGET FILE|DIR...\n", argv[0]);
    return 2;
  }
  std::string target = std::string("fuzz_") + argv[1];
  char* name = target.data();
  char** names = &name;
  int one = 1;
  LLVMFuzzerInitialize(&one, &names);
  std::vector<fs::path> files;
  for (int i = 2; i < argc; ++i) {
    if (fs::is_directory(argv[i])) {
      for (const auto& e : fs::recursive_directory_iterator(argv[i]))
        if (e.is_regular_file()) files.push_back(e.path());
    } else {
      files.emplace_back(argv[i]);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "%s: no inputs to replay\n", argv[1]);
    return 1;
  }
  int failed = 0;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const int refused = tograsp_fuzz_refused;
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    if (tograsp_fuzz_refused > refused && f.filename().string().rfind("ok-", 0) == 0) {
      std::fprintf(stderr, "%s: refused, but it is a valid seed\n", f.c_str());
      ++failed;
    }
  }
  std::printf("%s: %zu inputs replayed, %d refused\n", argv[1], files.size(), tograsp_fuzz_refused);
  return failed ? 1 : 0;
}
