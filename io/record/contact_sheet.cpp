#include "io/record/contact_sheet.h"

#include <algorithm>
#include <cstdint>
#include <string>

namespace vpl {

namespace {

constexpr int kColumns = 8;
constexpr int kPad = 4;
constexpr int kCheckerPx = 8;  // the checker behind frames with alpha, in thumbnail pixels
constexpr int kGlyphScale = 2;                  // 3x5 glyphs drawn at 6x10 pixels
constexpr int kLabelHeight = 5 * kGlyphScale + 4;
constexpr std::uint8_t kBackground = 40, kLabelBackground = 20, kInk = 230;

// Digits 0-9, 3 columns x 5 rows, a row per 3 bits (high bit left).
constexpr std::uint8_t kDigits[10][5] = {
    {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7},
};

void fill(ImageRgba8& img, int x0, int y0, int w, int h, std::uint8_t v) {
    for (int y = std::max(0, y0); y < std::min(img.height, y0 + h); ++y)
        for (int x = std::max(0, x0); x < std::min(img.width, x0 + w); ++x) {
            std::uint8_t* p = &img.rgba[(std::size_t(y) * img.width + x) * 4];
            p[0] = p[1] = p[2] = v;
            p[3] = 255;
        }
}

void drawNumber(ImageRgba8& img, int x0, int y0, int number) {
    const std::string digits = std::to_string(number);
    for (std::size_t d = 0; d < digits.size(); ++d) {
        const std::uint8_t* glyph = kDigits[digits[d] - '0'];
        const int gx = x0 + int(d) * 4 * kGlyphScale;
        for (int row = 0; row < 5; ++row)
            for (int col = 0; col < 3; ++col)
                if (glyph[row] & (4 >> col))
                    fill(img, gx + col * kGlyphScale, y0 + row * kGlyphScale, kGlyphScale, kGlyphScale, kInk);
    }
}

}  // namespace

std::vector<int> sheetFrameIndices(int count) {
    std::vector<int> picked;
    if (count <= kMaxSheetFrames) {
        for (int i = 0; i < count; ++i) picked.push_back(i);
        return picked;
    }
    for (int k = 0; k < kMaxSheetFrames; ++k)
        picked.push_back(int((long long)k * (count - 1) / (kMaxSheetFrames - 1)));
    return picked;
}

ImageRgba8 contactSheet(const std::vector<SheetFrame>& frames) {
    const int width = frames.front().image.width, height = frames.front().image.height;
    const int factor = std::max(1, (width + kSheetThumbWidth - 1) / kSheetThumbWidth);
    const int thumbW = std::max(1, width / factor), thumbH = std::max(1, height / factor);
    const int n = int(frames.size()), columns = std::min(kColumns, n), rows = (n + columns - 1) / columns;
    ImageRgba8 sheet;
    sheet.width = kPad + columns * (thumbW + kPad);
    sheet.height = kPad + rows * (thumbH + kLabelHeight + kPad);
    sheet.rgba.assign(std::size_t(sheet.width) * sheet.height * 4, 255);
    fill(sheet, 0, 0, sheet.width, sheet.height, kBackground);
    for (int i = 0; i < n; ++i) {
        const ImageRgba8& img = frames[std::size_t(i)].image;
        const int x0 = kPad + (i % columns) * (thumbW + kPad), y0 = kPad + (i / columns) * (thumbH + kLabelHeight + kPad);
        for (int ty = 0; ty < thumbH; ++ty)
            for (int tx = 0; tx < thumbW; ++tx) {
                // Frames with alpha (a transparent background) show over a grey checker
                // of kCheckerPx squares; an opaque pixel shows as it is, byte for byte.
                const unsigned checker = ((tx / kCheckerPx) + (ty / kCheckerPx)) % 2 ? 153 : 204;
                unsigned sum[3] = {0, 0, 0};
                for (int y = ty * factor; y < (ty + 1) * factor; ++y)
                    for (int x = tx * factor; x < (tx + 1) * factor; ++x) {
                        const std::uint8_t* q = &img.rgba[(std::size_t(y) * img.width + x) * 4];
                        for (int c = 0; c < 3; ++c) sum[c] += (q[c] * q[3] + checker * (255u - q[3]) + 127u) / 255u;
                    }
                std::uint8_t* p = &sheet.rgba[(std::size_t(y0 + ty) * sheet.width + x0 + tx) * 4];
                for (int c = 0; c < 3; ++c) p[c] = std::uint8_t((sum[c] + factor * factor / 2) / (factor * factor));
                p[3] = 255;
            }
        fill(sheet, x0, y0 + thumbH, thumbW, kLabelHeight, kLabelBackground);
        drawNumber(sheet, x0 + 2, y0 + thumbH + 2, frames[std::size_t(i)].frame);
    }
    return sheet;
}

}  // namespace vpl
