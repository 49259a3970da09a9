#pragma once
// The shared third-party scenes (../shared/scenes, README there), each with
// the outcome the tests expect of it, so that no scene can drop out of an
// every-scene test unnoticed. Every one must load and render: lights_sphere's
// accessor min/max do not match its data (the README's validator counts), but
// the loader reads the data and not the bounds, so it renders too.
// SharedScenes.TheFolderHoldsExactlyTheListedScenes fails when a scene is
// added to the folder without an entry here.
#include "test_util.h"

#include <gtest/gtest.h>

#include <cctype>
#include <string>
#include <vector>

namespace vpltest {

struct SharedScene {
    const char* path;  // relative to the shared scenes folder
    const char* what;  // what it exercises
};

inline const std::vector<SharedScene>& sharedScenes() {
    static const std::vector<SharedScene> scenes = {
        {"animated_cube/03_animated_cube.gltf", "node animation"},
        {"cesium_milk_truck/CesiumMilkTruck.gltf", "textures, a mesh drawn by two nodes"},
        {"cesium_milk_truck/CesiumMilkTruck_draco.glb", "the same, Draco"},
        {"cornell_box/CornellBox.glb", "a closed room"},
        {"cornell_box/CornellBox_spot.glb", "a glTF spot light"},
        {"cornell_box/CornellBox_spot_draco.glb", "the same, Draco"},
        {"draco_2cylinder_engine/2CylinderEngine.gltf", "115k triangles over 82 nodes, Draco"},
        {"draco_box/Box_Draco.glb", "Draco, GLB"},
        {"draco_box_meta/BoxMetaDraco.gltf", "Draco with metadata"},
        {"lights_sphere/sphere_lights.gltf", "every punctual light kind; wrong accessor bounds"},
        {"stanford_bunny/bun_zipper.glb", "a 69k-triangle scan"},
        {"stanford_bunny/bun_zipper_draco.glb", "the same, Draco"},
        {"stanford_bunny/bunny_npm.glb", "a small scan"},
        {"stanford_bunny/bunny_npm_draco.glb", "the same, Draco"},
        {"statue_bust_man_wreath/BustManWreath.glb", "a textured 31k-triangle relic scan"},
        {"statue_bust_man_wreath/BustManWreath_draco.glb", "the same, Draco"},
    };
    return scenes;
}

// A test name for a scene: its file name with what gtest does not allow replaced.
inline std::string sharedSceneName(const ::testing::TestParamInfo<SharedScene>& info) {
    std::string name = info.param.path;
    name = name.substr(name.rfind('/') + 1);
    for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return name;
}

}  // namespace vpltest

// One test per shared scene: TEST_P(Suite, ...) { VPL_REQUIRE_SCENES(dir); ... GetParam().path ... }
#define VPL_ON_EVERY_SHARED_SCENE(Suite) \
    INSTANTIATE_TEST_SUITE_P(SharedScenes, Suite, ::testing::ValuesIn(vpltest::sharedScenes()), vpltest::sharedSceneName)
