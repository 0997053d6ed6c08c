// render/video_writer.h: what a player decodes from brakelab's MP4 is the colour that was drawn.
#include "brakelab/render/video_writer.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>

namespace brakelab {
namespace {

namespace fs = std::filesystem;

struct Rgb {
  double r, g, b;
};
const std::array<Rgb, 5> kColours = {
    {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {0.5, 0.25, 0.75}}};

// ITU-R BT.709-6 items 3.2-3.5, limited range: E'Y = 0.2126 R + 0.7152 G + 0.0722 B;
// Y = 16 + 219 E'Y, Cb = 128 + 224 (B - E'Y) / 1.8556, Cr = 128 + 224 (R - E'Y) / 1.5748.
std::array<double, 3> Bt709Codes(const Rgb& c) {
  const double ey = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
  return {16 + 219 * ey, 128 + 224 * (c.b - ey) / 1.8556, 128 + 224 * (c.r - ey) / 1.5748};
}

// One solid frame per colour, 64 × 64, through AddFrame; the path of the written video.
fs::path WriteSolidColours() {
  const fs::path path = fs::temp_directory_path() / "brakelab_video_writer_test.mp4";
  VideoWriter video(path, 64, 64, 30);
  for (const Rgb& c : kColours) {
    std::vector<std::uint8_t> rgba(64 * 64 * 4);
    for (size_t i = 0; i < rgba.size(); i += 4) {
      rgba[i] = static_cast<std::uint8_t>(std::lround(255 * c.r));
      rgba[i + 1] = static_cast<std::uint8_t>(std::lround(255 * c.g));
      rgba[i + 2] = static_cast<std::uint8_t>(std::lround(255 * c.b));
      rgba[i + 3] = 255;
    }
    video.AddFrame(rgba.data());
  }
  video.Close();
  return path;
}

double Mean(const std::vector<std::uint8_t>& plane) {
  double sum = 0;
  for (std::uint8_t v : plane) sum += v;
  return sum / static_cast<double>(plane.size());
}

TEST(VideoWriter, EncodesColoursAsTheirBt709LimitedRangeCodes) {
  const std::vector<DecodedFrame> frames = DecodeYuv420Frames(WriteSolidColours());
  ASSERT_EQ(frames.size(), kColours.size());
  for (size_t i = 0; i < kColours.size(); ++i) {
    // 0.5 for the 8-bit RGB input, 1.5 for the conversion's fixed-point rounding and x264.
    const auto want = Bt709Codes(kColours[i]);
    EXPECT_NEAR(Mean(frames[i].y), want[0], 2.0) << "colour " << i;
    EXPECT_NEAR(Mean(frames[i].cb), want[1], 2.0) << "colour " << i;
    EXPECT_NEAR(Mean(frames[i].cr), want[2], 2.0) << "colour " << i;
  }
}

TEST(VideoWriter, TagsTheStreamAsBt709LimitedRange) {
  const VideoInfo v = ProbeVideo(WriteSolidColours());
  EXPECT_EQ(v.color_space, "bt709");
  EXPECT_EQ(v.color_range, "tv");
  EXPECT_EQ(v.frames, static_cast<long>(kColours.size()));
}

}  // namespace
}  // namespace brakelab
