// What the public API promises as a whole: the umbrella header has every
// public header, no header leaks internals, and what the evaluator asks of a
// tracker by name never builds one.
#include <fstream>
#include <sstream>

#include "ilnet/ilnet.hpp"
#include "test_util.hpp"

using namespace ilnet;
using namespace ilnet::test;

namespace {

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const fs::path kPublic = fs::path(ILNET_SOURCE_DIR) / "include" / "ilnet";

}  // namespace

TEST(PublicApi, UmbrellaHeaderIncludesEveryPublicHeader) {
  const std::string umbrella = text_of(kPublic / "ilnet.hpp");
  int headers = 0;
  for (const auto& entry : fs::directory_iterator(kPublic)) {
    const std::string name = entry.path().filename().string();
    if (name == "ilnet.hpp") continue;
    ++headers;
    EXPECT_NE(umbrella.find("#include \"ilnet/" + name + "\""), std::string::npos) << name;
  }
  EXPECT_GE(headers, 10);
}

TEST(PublicApi, HeadersLeakNoInternals) {
  for (const auto& entry : fs::directory_iterator(kPublic)) {
    const std::string text = text_of(entry.path()), name = entry.path().filename().string();
    EXPECT_EQ(text.find("namespace fs"), std::string::npos) << name << " defines an fs alias for its users";
    EXPECT_EQ(text.find("videoio"), std::string::npos) << name << " pulls OpenCV's videoio in";
    for (auto at = text.find("#include \""); at != std::string::npos; at = text.find("#include \"", at + 1))
      EXPECT_EQ(text.compare(at, 16, "#include \"ilnet/"), 0) << name << " includes a non-public header";
  }
}

// register_tracker's info answers is_randomised / tracker_info: the maker is
// never called for it (building a CNN tracker loads its model).
TEST(PublicApi, TrackerInfoComesFromTheRegistrationNotAnInstance) {
  static int built = 0;
  register_tracker("never_built", [](const TrackerOptions&) -> std::unique_ptr<Tracker> {
    ++built;
    throw Error("never_built: must not be built");
  }, TrackerInfo{true, "", "", ""});
  EXPECT_TRUE(is_randomised("never_built"));
  EXPECT_TRUE(tracker_info("never_built").randomised);
  EXPECT_EQ(built, 0);
  EXPECT_TRUE(is_randomised("ilnet"));
  EXPECT_FALSE(is_randomised("csrt"));
  EXPECT_EQ(tracker_info("ilnet").backbone, IlnetParams{}.backbone);
  EXPECT_EQ(tracker_info("ilnet").baseline, "mdnet");
  EXPECT_FALSE(tracker_info("kcf").score_note.empty());
  EXPECT_NE(error_of([] { tracker_info("nosuch"); }).find("unknown tracker 'nosuch'"), std::string::npos);
  // The factory tests build every registered tracker: take this one out again.
  register_tracker("never_built", [](const TrackerOptions&) { return create_tracker("kcf"); });
}
