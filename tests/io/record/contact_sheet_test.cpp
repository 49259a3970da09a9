// The contact sheet: layout, thumbnails that are the frames' area averages,
// labels drawn, and which frames a long run shows.
#include "io/record/contact_sheet.h"

#include <gtest/gtest.h>

namespace {

using vpl::ImageRgba8;
using vpl::SheetFrame;

// A frame whose pixel (x, y) is (x, y, frame, 255): every thumbnail pixel's
// expected value is the mean over its block.
ImageRgba8 ramp(int w, int h, int frame) {
    ImageRgba8 img{w, h, std::vector<std::uint8_t>(std::size_t(w) * h * 4)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::uint8_t* p = &img.rgba[(std::size_t(y) * w + x) * 4];
            p[0] = std::uint8_t(x), p[1] = std::uint8_t(y), p[2] = std::uint8_t(frame), p[3] = 255;
        }
    return img;
}

TEST(ContactSheet, ThumbnailsAreAreaAveragesInAGridWithLabels) {
    // 200 wide: reduced by 2 to 100 x 30; 10 frames: 8 columns, 2 rows.
    std::vector<SheetFrame> frames;
    for (int f = 0; f < 10; ++f) frames.push_back({f + 90, ramp(200, 60, f * 20)});
    const ImageRgba8 sheet = vpl::contactSheet(frames);
    const int pad = 4, label = 14, thumbW = 100, thumbH = 30;
    EXPECT_EQ(sheet.width, pad + 8 * (thumbW + pad));
    EXPECT_EQ(sheet.height, pad + 2 * (thumbH + label + pad));
    // Frame 9 sits in row 1, column 1; its thumbnail pixel (10, 5) averages x 20..21, y 10..11.
    const int x0 = pad + 1 * (thumbW + pad), y0 = pad + 1 * (thumbH + label + pad);
    const std::uint8_t* p = &sheet.rgba[(std::size_t(y0 + 5) * sheet.width + x0 + 10) * 4];
    EXPECT_EQ(int(p[0]), 21);  // (20 + 21 + 20 + 21) / 4 = 20.5, rounded up
    EXPECT_EQ(int(p[1]), 11);
    EXPECT_EQ(int(p[2]), 180);
    // The label strip under it holds ink (the digits of 99) and background.
    int ink = 0;
    for (int y = y0 + thumbH; y < y0 + thumbH + label; ++y)
        for (int x = x0; x < x0 + thumbW; ++x) ink += sheet.rgba[(std::size_t(y) * sheet.width + x) * 4] > 200;
    EXPECT_GT(ink, 20);
    EXPECT_LT(ink, thumbW * label / 2);
}

// A frame with alpha (a transparent background) shows over a grey checker:
// transparent pixels are the checker's, opaque ones the frame's, half-covered
// ones between.
TEST(ContactSheet, AFrameWithAlphaShowsOverAChecker) {
    ImageRgba8 img{32, 16, std::vector<std::uint8_t>(32 * 16 * 4, 0)};
    for (int y = 0; y < 16; ++y)
        for (int x = 16; x < 32; ++x) {
            std::uint8_t* p = &img.rgba[(std::size_t(y) * 32 + x) * 4];
            p[0] = 255, p[1] = 0, p[2] = 0, p[3] = x < 24 ? 255 : 128;
        }
    const ImageRgba8 sheet = vpl::contactSheet({{0, img}});
    const int pad = 4;
    auto at = [&](int x, int y) { return &sheet.rgba[(std::size_t(pad + y) * sheet.width + pad + x) * 4]; };
    EXPECT_EQ(int(at(1, 1)[0]), 204);  // transparent: the checker's light square
    EXPECT_EQ(int(at(9, 1)[0]), 153);  // and its dark one
    EXPECT_EQ(int(at(9, 1)[1]), 153);
    EXPECT_EQ(int(at(17, 1)[0]), 255);  // opaque red as it is
    EXPECT_EQ(int(at(17, 1)[1]), 0);
    EXPECT_EQ(int(at(25, 1)[0]), (255 * 128 + 153 * 127 + 127) / 255);  // half over the dark square
    EXPECT_EQ(int(at(25, 1)[1]), (153 * 127 + 127) / 255);
}

TEST(ContactSheet, LongRunsShowEvenlySpacedFramesFirstAndLastIncluded) {
    EXPECT_EQ(vpl::sheetFrameIndices(1), std::vector<int>{0});
    EXPECT_EQ(vpl::sheetFrameIndices(64).size(), 64u);
    const std::vector<int> many = vpl::sheetFrameIndices(1000);
    ASSERT_EQ(many.size(), std::size_t(vpl::kMaxSheetFrames));
    EXPECT_EQ(many.front(), 0);
    EXPECT_EQ(many.back(), 999);
    for (std::size_t i = 1; i < many.size(); ++i) EXPECT_GT(many[i], many[i - 1]);
}

}  // namespace
