#pragma once
// Scenes the project makes with its own code, written as Draco-compressed GLB
// so that they travel the same loader path as user scans.
#include <cstdint>
#include <string>
#include <vector>

namespace vpl {

// What a path naming something the project makes begins with: generated:NAME
// for a scene (below), generated:sky for the environment (environment_source.h).
inline constexpr const char* kGeneratedPrefix = "generated:";

// Names of the generators ("relic_room", ...).
std::vector<std::string> generatedSceneNames();

// GLB bytes of a generated scene. Throws InputError for an unknown name.
std::vector<std::uint8_t> generateSceneGlb(const std::string& name);

}  // namespace vpl
