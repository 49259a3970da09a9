#pragma once
// Where a command may write, stated once for every command that writes a
// folder (render and reference's output folder, --update-goldens' goldens
// folder, compare's --diff folder, farm's job folder and chunk folders;
// docs/cli.md "What vplpool writes, and where"):
// 1. A folder written into holds none of the files the command reads: the
//    scene's files (the glTF, its buffers and images), the images it compares.
//    Its outputs' names could be theirs (a texture named frame_0000.png), and
//    an input's folder is no place for outputs anyway.
// 2. Two folders a command keeps apart (the output folder and the goldens it
//    checks against, --diff and the folders it compares, a job folder and the
//    output folders its tasks write) are never the same, and neither contains
//    the other: a check of a folder against itself passes whatever it holds.
// Each refusal is an InputError at the place that chose the folder (--out,
// the config's output.folder, --check-against, --diff, --job-dir), before
// anything is written. Which files in such a folder are this program's own is
// the other half of the rule: isOwnOutputName in io/record/run_folder.h.
#include "pipeline/error.h"

#include <filesystem>
#include <string>
#include <vector>

namespace vpl {

// A folder a command writes into or keeps apart from one it writes.
struct FolderUse {
    std::string path;  // as given
    SourceLoc where;   // what chose it
    std::string role;  // for messages: "output folder", "goldens folder", "job folder", ...
};

// One spelling per folder: absolute, symbolic links of the part that exists
// resolved, "." and ".." gone, no trailing separator.
std::filesystem::path canonicalFolder(const std::string& path);

// True when `path` is `folder` or lies anywhere inside it (both canonical).
bool isSameOrInside(const std::filesystem::path& path, const std::filesystem::path& folder);

// Rules 1 and 2 for `target`: refuses it when it holds one of `filesRead`
// directly (naming up to three, and `readBy`: "the scene X reads"), or when it
// is, contains or lies inside a folder of `apart`.
void checkFolderToWrite(const FolderUse& target, const std::vector<std::string>& filesRead, const std::string& readBy,
                        const std::vector<FolderUse>& apart = {});

}  // namespace vpl
