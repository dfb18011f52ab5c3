// Runs a libFuzzer harness over every file of a corpus folder, without
// libFuzzer: the seed corpus becomes a regular test in the normal (g++) build.
//   replay <corpus folder>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus folder>\n", argv[0]);
    return 2;
  }
  const std::filesystem::path folder = argv[1];
  std::error_code code;
  std::vector<std::filesystem::path> inputs;
  for (std::filesystem::directory_iterator it(folder, code), end;
       !code && it != end;
       it.increment(code)) {
    if (it->is_regular_file()) inputs.push_back(it->path());
  }
  if (code) {
    std::fprintf(stderr, "%s: %s\n", folder.c_str(), code.message().c_str());
    return 1;
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "%s: no inputs\n", folder.c_str());
    return 1;
  }
  std::sort(inputs.begin(), inputs.end());
  for (const std::filesystem::path& input : inputs) {
    std::ifstream file(input, std::ios::binary);
    if (!file) {
      std::fprintf(stderr, "%s: cannot open\n", input.c_str());
      return 1;
    }
    const std::string data((std::istreambuf_iterator<char>(file)),
                           std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(data.data()),
                           data.size());
  }
  std::printf("replayed %zu inputs from %s\n", inputs.size(), folder.c_str());
  return 0;
}
