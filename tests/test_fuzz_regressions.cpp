// Replays every input the fuzzers kept (tests/fuzz/regressions/TARGET/) and every seed
// (tests/fuzz/corpus/TARGET/) on the same entry points the libFuzzer targets call
// (tests/fuzz/fuzz_entries.hpp): none may crash or break a checked property.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_entries.hpp"

namespace fs = std::filesystem;

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> out;
  for (const char* kind : {"regressions", "corpus"}) {
    const fs::path dir = fs::path(GRANSEG_SOURCE_DIR) / "tests" / "fuzz" / kind / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name[0] != '.' && name.rfind("README", 0) != 0) out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

void replay(const std::string& target, Entry entry) {
  const auto files = inputs(target);
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string bytes = ss.str();
    try {
      entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << target << ": " << f.string() << ": " << e.what();
    } catch (...) {
      ADD_FAILURE() << target << ": " << f.string() << ": unknown exception";
    }
  }
  std::cout << "[ replayed ] " << files.size() << " " << target << " inputs\n";
}

TEST(FuzzRegressions, Config) { replay("config", granseg::fuzz::config); }
TEST(FuzzRegressions, Xyz) { replay("xyz", granseg::fuzz::xyz); }
TEST(FuzzRegressions, Checkpoint) { replay("checkpoint", granseg::fuzz::checkpoint); }
TEST(FuzzRegressions, CheckpointPayload) { replay("checkpoint_payload", granseg::fuzz::checkpoint_payload); }

// The payload mode really reaches the decoder: a good checkpoint's payload, wrapped
// again, decodes.
TEST(FuzzRegressions, PayloadModeWrapsAValidHeader) {
  granseg::Checkpoint<2> c;
  c.config_toml = "x";
  c.blocks = {{"profiles", "abc"}, {"flow", ""}};
  const std::string good = granseg::encode_checkpoint(c);
  const std::string again = granseg::fuzz::with_header(2, std::string_view(good).substr(32));
  EXPECT_EQ(again, good);
  EXPECT_NO_THROW(granseg::decode_checkpoint<2>(again, "test"));
}

}  // namespace
