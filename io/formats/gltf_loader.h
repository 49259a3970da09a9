#pragma once
// glTF 2.0 (.gltf, .glb) with KHR_draco_mesh_compression into the scene model.
// Every structural problem is an InputError naming the file and the JSON path
// (e.g. "meshes[2].primitives[0].indices"); declared sizes are checked against
// the data before anything is allocated. Nothing here throws anything else.
// Buffer and image URIs may reach only the files `policy` allows (the scene's
// folder and below, plus its extra folders: io/formats/uri_policy.h); a URI leading
// elsewhere is an InputError at its JSON path (e.g. "buffers[0].uri") that
// says nothing of what lies there. Scene::sourceFiles lists every file read.
#include "io/formats/uri_policy.h"
#include "pipeline/scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vpl {

// Loads a file; its extension (.gltf or .glb, or the GLB magic) picks the parser.
Scene loadGltfFile(const std::string& path, const UriPolicy& policy = {});

// Loads GLB bytes held in memory; `name` is used in messages and as sourcePath.
Scene loadGlbFromMemory(const std::vector<std::uint8_t>& glb, const std::string& name, const UriPolicy& policy = {});

// Loads .gltf JSON or GLB bytes held in memory (GLB when they start with the
// GLB magic); `name` is used in messages and as sourcePath, and external URIs
// resolve against its folder.
Scene loadGltfFromMemory(const std::vector<std::uint8_t>& bytes, const std::string& name,
                         const UriPolicy& policy = {});

// Human-readable summary for `vplpool inspect`: nodes, meshes, triangles,
// materials, textures, lights, cameras, animations, extensions, bounds.
std::string describeScene(const Scene& scene);

}  // namespace vpl
