#pragma once
// A contact sheet: a run's frames small, in a grid, each labelled with its
// frame number, in one image (contact_sheet.png beside the frames).
#include "io/formats/image_io.h"

#include <string>
#include <vector>

namespace vpl {

struct SheetFrame {
    int frame = 0;
    ImageRgba8 image;
};

// The most frames one sheet shows; longer runs show this many, evenly spaced
// from the first to the last.
inline constexpr int kMaxSheetFrames = 64;
// Thumbnails are at most this wide (and never wider than the frame).
inline constexpr int kSheetThumbWidth = 160;
// Its file name in the output folder.
inline constexpr const char* kContactSheetName = "contact_sheet.png";

// Which of `count` frames (indices 0..count-1) a sheet shows: all up to
// kMaxSheetFrames, else that many evenly spaced, the first and last included.
std::vector<int> sheetFrameIndices(int count);

// The sheet of `frames` (all the same size, at least one): up to 8 columns,
// each thumbnail an area-averaged reduction of its frame (integer factor so
// pixels stay square; a frame with alpha shown over a grey checker), a dark
// label strip under it with the frame number.
ImageRgba8 contactSheet(const std::vector<SheetFrame>& frames);

}  // namespace vpl
