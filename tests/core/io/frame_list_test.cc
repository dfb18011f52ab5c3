#include "core/io/frame_list.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;
using std::string_literals::operator""s;

// Paths and line of a triplet, for EXPECT_EQ with a readable failure.
std::string Describe(const FrameTriplet& frame) {
  return frame.rgb + " | " + frame.depth + " | " + frame.thermal + " @" +
         std::to_string(frame.line);
}

std::vector<std::string> Describe(const std::vector<FrameTriplet>& frames) {
  std::vector<std::string> described;
  for (const FrameTriplet& frame : frames) described.push_back(Describe(frame));
  return described;
}

std::vector<FrameTriplet> ListOk(const std::string& content,
                                 const std::string& base_dir = "") {
  std::vector<FrameTriplet> frames;
  std::string error;
  EXPECT_TRUE(ParseFrameList(content, "frames.txt", base_dir, &frames, &error))
      << error;
  EXPECT_TRUE(error.empty()) << "error written on success";
  return frames;
}

std::string ListFails(const std::string& content) {
  std::vector<FrameTriplet> frames = {FrameTriplet{"r", "d", "t", 7}};
  std::string error;
  EXPECT_FALSE(ParseFrameList(content, "frames.txt", "base", &frames, &error))
      << content;
  EXPECT_EQ(frames.size(), 1u) << "output written on failure";
  return error;
}

FrameTriplet TripletOk(const std::string& value) {
  FrameTriplet frame;
  frame.line = 5;
  std::string error;
  EXPECT_TRUE(ParseFrameTriplet(value, &frame, &error)) << error;
  return frame;
}

std::string TripletFails(const std::string& value) {
  FrameTriplet frame{"r", "d", "t", 7};
  std::string error;
  EXPECT_FALSE(ParseFrameTriplet(value, &frame, &error)) << value;
  EXPECT_EQ(frame.rgb, "r") << "output written on failure";
  return error;
}

// ---- ParseFrameList: accepted lists -----------------------------------------

TEST(ParseFrameList, OneTripletPerLineWithLineNumbers) {
  EXPECT_EQ(
      Describe(ListOk("a_rgb.png,a_depth.png,a_thermal.png\n"
                      "b_rgb.png,b_depth.png,b_thermal.png\n")),
      (std::vector<std::string>{"a_rgb.png | a_depth.png | a_thermal.png @1",
                                "b_rgb.png | b_depth.png | b_thermal.png @2"}));
}

TEST(ParseFrameList, CommentsBlankLinesAndSpaces) {
  const std::string content =
      "# rgb,depth,thermal\n"
      "\n"
      "   \t \n"
      "  # an indented comment\n"
      "  r1.png ,\td1.png\t,  t1.png   # frame one, with a comment\n"
      "r2.png,d2.png,t2.png\t# after a tab\n"
      "r3.png,d3.png,t3.png#not a comment\n"
      "my photos/r4.png, my depth/d4.png, my thermal/t4.png\n";
  EXPECT_EQ(Describe(ListOk(content)),
            (std::vector<std::string>{
                "r1.png | d1.png | t1.png @5",
                "r2.png | d2.png | t2.png @6",
                "r3.png | d3.png | t3.png#not a comment @7",
                "my photos/r4.png | my depth/d4.png | my thermal/t4.png @8"}));
}

// The example of docs/formats.md, "Frame lists".
TEST(ParseFrameList, TheDocumentedExample) {
  const std::string content =
      "# rgb,depth,thermal                                     <- what the "
      "writer puts first\n"
      "frame_000_rgb.png,frame_000_depth.png,frame_000_thermal.png\n"
      "rgb/001.jpg , depth/001.png , /data/thermal/001.jpg     # spaces around "
      "paths are trimmed\n"
      "rgb/002.jpg\tdepth/002.png\tthermal/002.jpg             # no comma: "
      "tabs or spaces separate\n"
      "my photos/take#3.jpg,depth/003.png,thermal/003.jpg      # 'take#3': '#' "
      "after a non-space\n";
  EXPECT_EQ(Describe(ListOk(content, "/lists")),
            (std::vector<std::string>{
                "/lists/frame_000_rgb.png | /lists/frame_000_depth.png | "
                "/lists/frame_000_thermal.png @2",
                "/lists/rgb/001.jpg | /lists/depth/001.png | "
                "/data/thermal/001.jpg @3",
                "/lists/rgb/002.jpg | /lists/depth/002.png | "
                "/lists/thermal/002.jpg @4",
                "/lists/my photos/take#3.jpg | /lists/depth/003.png | "
                "/lists/thermal/003.jpg @5"}));
}

TEST(ParseFrameList, HashAfterANonSpaceIsPartOfAPath) {
  EXPECT_EQ(
      Describe(ListOk("rgb/a#1.png,depth/#2.png,t#.png\n")),
      (std::vector<std::string>{"rgb/a#1.png | depth/#2.png | t#.png @1"}));
}

TEST(ParseFrameList, CrlfAndByteOrderMark) {
  const std::string content =
      "\xEF\xBB\xBF"
      "r1.png,d1.png,t1.png\r\n"
      "\r\n"
      "# comment\r\n"
      "r2.png,d2.png,t2.png\r\n";
  EXPECT_EQ(Describe(ListOk(content)),
            (std::vector<std::string>{"r1.png | d1.png | t1.png @1",
                                      "r2.png | d2.png | t2.png @4"}));
  // No final newline, and a BOM before a comment line.
  EXPECT_EQ(Describe(ListOk("\xEF\xBB\xBF# c\r\nr.png,d.png,t.png")),
            (std::vector<std::string>{"r.png | d.png | t.png @2"}));
}

TEST(ParseFrameList, WhitespaceSeparatedWithoutCommas) {
  const std::string content =
      "r1.png\td1.png\tt1.png\n"
      "  r2.png    d2.png \t t2.png  # runs of spaces\n";
  EXPECT_EQ(Describe(ListOk(content)),
            (std::vector<std::string>{"r1.png | d1.png | t1.png @1",
                                      "r2.png | d2.png | t2.png @2"}));
}

TEST(ParseFrameList, RelativePathsResolvedAgainstBaseDir) {
  const std::string content =
      "rgb/1.png,/abs/depth/1.png,../thermal/1.png\n"
      "./r.png d.png /t.png\n";
  EXPECT_EQ(Describe(ListOk(content, "/data/session")),
            (std::vector<std::string>{
                "/data/session/rgb/1.png | /abs/depth/1.png | "
                "/data/session/../thermal/1.png @1",
                "/data/session/./r.png | /data/session/d.png | /t.png @2"}));
  // One '/' when base_dir already ends with one; a relative base_dir.
  EXPECT_EQ(
      Describe(ListOk("r.png,d.png,t.png\n", "/data/")),
      (std::vector<std::string>{"/data/r.png | /data/d.png | /data/t.png @1"}));
  EXPECT_EQ(
      Describe(ListOk("r.png,d.png,/t.png\n", "session")),
      (std::vector<std::string>{"session/r.png | session/d.png | /t.png @1"}));
  // base_dir "": as given.
  EXPECT_EQ(Describe(ListOk("r.png,d.png,/t.png\n", "")),
            (std::vector<std::string>{"r.png | d.png | /t.png @1"}));
}

TEST(ParseFrameList, TenThousandFramesAreAccepted) {
  std::string content;
  for (int i = 0; i < 10000; ++i) content += "r,d,t\n";
  EXPECT_EQ(ListOk(content).size(), 10000u);
}

// ---- ParseFrameList: errors -------------------------------------------------

TEST(ParseFrameList, ErrorsNameTheFileLineAndText) {
  struct Case {
    std::string content;
    std::string error;
  };
  const std::vector<Case> cases = {
      {"r,d,t\n\nr.png,d.png\n",
       "frames.txt:3: expected 3 paths rgb,depth,thermal, found 2: "
       "'r.png,d.png'"},
      {"r.png,d.png,t.png,x.png\n",
       "frames.txt:1: expected 3 paths rgb,depth,thermal, found 4: "
       "'r.png,d.png,t.png,x.png'"},
      {"r,d,t,\r\n",
       "frames.txt:1: expected 3 paths rgb,depth,thermal, found 4: 'r,d,t,'"},
      {"# c\nr.png d.png\n",
       "frames.txt:2: expected 3 paths rgb,depth,thermal, found 2: "
       "'r.png d.png'"},
      {"r.png\td.png\tt.png\tx.png\n",
       "frames.txt:1: expected 3 paths rgb,depth,thermal, found 4: "
       "'r.png\\td.png\\tt.png\\tx.png'"},
      {"only_one.png\n",
       "frames.txt:1: expected 3 paths rgb,depth,thermal, found 1: "
       "'only_one.png'"},
      // The comment cuts the line after "shot": the rest is lost.
      {"shot #1.png,d.png,t.png\n",
       "frames.txt:1: expected 3 paths rgb,depth,thermal, found 1: "
       "'shot #1.png,d.png,t.png'"},
      {",d.png,t.png\n",
       "frames.txt:1: the rgb path (field 1) is empty: ',d.png,t.png'"},
      {"r,d,t\nr.png, \t ,t.png\n",
       "frames.txt:2: the depth path (field 2) is empty: 'r.png, \\t ,t.png'"},
      {"r.png,d.png,  # no thermal\n",
       "frames.txt:1: the thermal path (field 3) is empty: "
       "'r.png,d.png,  # no thermal'"},
      {"r,d,t\nr.png,d\0.png,t.png\n"s,
       "frames.txt:2: NUL byte in the line: 'r.png,d\\x00.png,t.png'"},
      {"r,d,t # \0 in a comment\n"s,
       "frames.txt:1: NUL byte in the line: 'r,d,t # \\x00 in a comment'"},
      {"caf\xC3\xA9.png,d.png\n",
       "frames.txt:1: expected 3 paths rgb,depth,thermal, found 2: "
       "'caf\\xC3\\xA9.png,d.png'"},
      {"", "frames.txt: no frames (one rgb,depth,thermal line per frame)"},
      {"\xEF\xBB\xBF# rgb,depth,thermal\r\n\r\n  \t\n",
       "frames.txt: no frames (one rgb,depth,thermal line per frame)"},
  };
  for (const Case& c : cases) EXPECT_EQ(ListFails(c.content), c.error);
}

TEST(ParseFrameList, FirstBadLineIsReported) {
  EXPECT_EQ(ListFails("r,d,t\nr,,t\nr,d\n"),
            "frames.txt:2: the depth path (field 2) is empty: 'r,,t'");
}

TEST(ParseFrameList, LongLinesAreShortenedInMessages) {
  const std::string long_path(300, 'x');
  const std::string error = ListFails(long_path + "," + long_path + "\n");
  EXPECT_EQ(error,
            "frames.txt:1: expected 3 paths rgb,depth,thermal, found 2: '" +
                std::string(120, 'x') + "...'");
}

TEST(ParseFrameList, MoreThanTenThousandFrames) {
  std::string content = "# header\n";
  for (int i = 0; i < 10001; ++i) content += "r,d,t\n";
  // Frame 10001 is on line 10002 (after the comment).
  EXPECT_EQ(ListFails(content),
            "frames.txt:10002: more than 10000 frames: 'r,d,t'");
}

TEST(ParseFrameList, ContentOverOneMebibyte) {
  // One frame and a long comment: the size alone decides.
  const std::string frame = "r.png,d.png,t.png\n";
  const size_t one_mib = size_t{1} << 20;
  std::string content =
      frame + "#" + std::string(one_mib - frame.size() - 2, 'x') + "\n";
  ASSERT_EQ(content.size(), one_mib);
  EXPECT_EQ(ListOk(content).size(), 1u) << "exactly 1 MiB is accepted";
  content += "\n";
  EXPECT_EQ(ListFails(content),
            "frames.txt: 1048577 bytes, more than the 1 MiB a frame list may "
            "have");
}

// ---- ParseFrameTriplet ------------------------------------------------------

TEST(ParseFrameTriplet, ValuesOfTheFramesFlag) {
  EXPECT_EQ(Describe(TripletOk("rgb.jpg,depth.png,thermal.jpg")),
            "rgb.jpg | depth.png | thermal.jpg @0");
  EXPECT_EQ(Describe(TripletOk(" rgb.jpg , depth.png ,\tthermal.jpg ")),
            "rgb.jpg | depth.png | thermal.jpg @0");
  EXPECT_EQ(Describe(TripletOk("rgb.jpg depth.png\tthermal.jpg")),
            "rgb.jpg | depth.png | thermal.jpg @0");
  // No comments and no base folder: '#' is a path character, paths as given.
  EXPECT_EQ(Describe(TripletOk("/a/r.png,d #1.png,#t.png")),
            "/a/r.png | d #1.png | #t.png @0");
  EXPECT_EQ(Describe(TripletOk("my photos/r.png,../d.png,./t.png")),
            "my photos/r.png | ../d.png | ./t.png @0");
}

TEST(ParseFrameTriplet, Errors) {
  EXPECT_EQ(TripletFails("rgb.jpg,depth.png"),
            "'rgb.jpg,depth.png': expected 3 paths rgb,depth,thermal separated "
            "by commas");
  EXPECT_EQ(
      TripletFails("a,b,c,d"),
      "'a,b,c,d': expected 3 paths rgb,depth,thermal separated by commas");
  EXPECT_EQ(
      TripletFails("rgb.jpg"),
      "'rgb.jpg': expected 3 paths rgb,depth,thermal separated by commas");
  EXPECT_EQ(TripletFails(""),
            "'': expected 3 paths rgb,depth,thermal separated by commas");
  EXPECT_EQ(
      TripletFails("a b c d"),
      "'a b c d': expected 3 paths rgb,depth,thermal separated by commas");
  EXPECT_EQ(TripletFails("r,d, "),
            "'r,d, ': the thermal path (field 3) is empty");
  EXPECT_EQ(TripletFails(",d,t"), "',d,t': the rgb path (field 1) is empty");
  EXPECT_EQ(TripletFails("r,d\nx,t"),
            "'r,d\\x0Ax,t': NUL byte or newline in the value");
  EXPECT_EQ(TripletFails("r,d\0,t"s),
            "'r,d\\x00,t': NUL byte or newline in the value");
}

// ---- FrameListToText --------------------------------------------------------

TEST(FrameListToText, Layout) {
  const std::vector<FrameTriplet> frames = {
      {"rgb/0.png", "depth/0.png", "thermal/0.png", 9},
      {"/abs/1 a.png", "d#1.png", "t.png", 0}};
  EXPECT_EQ(FrameListToText(frames),
            "# rgb,depth,thermal\n"
            "rgb/0.png,depth/0.png,thermal/0.png\n"
            "/abs/1 a.png,d#1.png,t.png\n");
  EXPECT_EQ(FrameListToText({}), "# rgb,depth,thermal\n");
  EXPECT_THAT(ListFails(FrameListToText({})), HasSubstr("no frames"));
}

TEST(FrameListToText, RoundTripIsExact) {
  // Awkward but writable paths: inner spaces, '#' after a non-space, UTF-8,
  // a BOM-like prefix on the first path, backslashes, quotes.
  const std::vector<FrameTriplet> frames = {
      {"rgb/0.png", "depth/0.png", "thermal/0.png", 0},
      {"\xEF\xBB\xBF"
       "r.png",
       "d\\x.png",
       "'t'.png",
       0},
      {"my photos/caf\xC3\xA9.jpg", "a#b", "c  d\te", 0},
      {"/abs/r.png", "../d.png", "./t.png", 0},
      {"r\rx.png", "d", "t", 0},
  };
  std::vector<FrameTriplet> again;
  std::string error;
  ASSERT_TRUE(
      ParseFrameList(FrameListToText(frames), "frames.txt", "", &again, &error))
      << error;
  ASSERT_EQ(again.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(again[i].rgb, frames[i].rgb);
    EXPECT_EQ(again[i].depth, frames[i].depth);
    EXPECT_EQ(again[i].thermal, frames[i].thermal);
    EXPECT_EQ(again[i].line, static_cast<int>(i) + 2);
  }
}

TEST(CanWriteFramePath, WhatTheWriterRefuses) {
  EXPECT_TRUE(CanWriteFramePath("rgb/0.png"));
  EXPECT_TRUE(CanWriteFramePath("a b#c"));
  EXPECT_TRUE(CanWriteFramePath("a#b"));
  EXPECT_FALSE(CanWriteFramePath(""));
  EXPECT_FALSE(CanWriteFramePath("a,b"));
  EXPECT_FALSE(CanWriteFramePath("a\nb"));
  EXPECT_FALSE(CanWriteFramePath("a\0b"s));
  EXPECT_FALSE(CanWriteFramePath(" a"));
  EXPECT_FALSE(CanWriteFramePath("a\t"));
  EXPECT_FALSE(CanWriteFramePath("a\r"));
  EXPECT_FALSE(CanWriteFramePath("#a"));
  EXPECT_FALSE(CanWriteFramePath("a #b"));
  EXPECT_FALSE(CanWriteFramePath("a\t#b"));
}

TEST(FrameListToTextDeathTest, RefusesPathsItCannotWriteReadably) {
  for (const std::string bad : {"a,b", "a\nb", " a", "a ", "#a", "a #b", ""}) {
    const std::vector<FrameTriplet> frames = {{"r.png", bad, "t.png", 0}};
    EXPECT_DEATH(FrameListToText(frames), "cannot be written readably") << bad;
  }
}

}  // namespace
}  // namespace calib
