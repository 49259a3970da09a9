#pragma once
// The config's `environment:` (pipeline/config.h EnvironmentSpec) made into the
// scene's environment light (pipeline/environment.h): an image read through
// the reader the program installs (OpenImageIO in the vplpool binary:
// io/formats/image_any.h readEnvironmentImage), generated:sky, or a uniform
// colour. Programs without a reader (the GPU bench, the fuzzers) take the
// last two and refuse files, naming the file and the reason.
#include "io/formats/image_io.h"
#include "pipeline/config.h"
#include "pipeline/environment.h"

#include <memory>

namespace vpl {

// Reads an image as linear RGB, refusing one of more than `maxTexels` texels
// before reading its pixels; throws InputError naming the file.
using EnvironmentImageReader = ImageRgbF (*)(const std::string& path, long long maxTexels);
// Installed once at start-up, before any scene is loaded.
void setEnvironmentImageReader(EnvironmentImageReader reader);

// The one generated environment, and its size.
inline constexpr const char* kGeneratedSky = "generated:sky";
inline constexpr int kGeneratedSkyWidth = 256, kGeneratedSkyHeight = 128;

// Null when the spec is not present. InputError at the spec's file (or key)
// for a file that is missing, unreadable, too large, or holds a negative or
// non-finite texel.
std::shared_ptr<const Environment> loadEnvironment(const EnvironmentSpec& spec);

}  // namespace vpl
