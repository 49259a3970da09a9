// libFuzzer target: any text through the YAML config parser and, when it
// parses, through the checks and frame resolution a render runs first, against
// a small scene that has a spot light "Spot" and a camera "ShowcaseCam" (the
// names docs/config.md uses), so overrides can resolve. Bad input must be an
// InputError; anything else is a finding.
#include "io/config_yaml.h"
#include "io/glb_writer.h"
#include "io/gltf_loader.h"
#include "pipeline/error.h"
#include "pipeline/frame.h"
#include "pipeline/procedural.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace {

const vpl::Scene& fuzzScene() {
    static const vpl::Scene scene = [] {
        vpl::GlbScene s;
        s.materials.push_back(vpl::GlbMaterial{"grey", glm::vec4(0.5f, 0.5f, 0.5f, 1.f)});
        s.meshes.push_back(vpl::GlbMesh{"room", vpl::makeBox(glm::vec3(-2.f, 0.f, -2.f), glm::vec3(2.f, 3.f, 2.f),
                                                             vpl::Facing::Inward),
                                        0});
        vpl::GlbLight spot;
        spot.name = "Spot";
        spot.type = vpl::LightType::Spot;
        spot.intensity = 20.f;
        s.lights.push_back(spot);
        vpl::GlbCamera cam;
        cam.name = "ShowcaseCam";
        s.cameras.push_back(cam);
        vpl::GlbNode room;
        room.mesh = 0;
        vpl::GlbNode light;
        light.light = 0;
        light.translation = glm::vec3(0.f, 2.8f, 0.f);
        light.rotation = glm::angleAxis(-1.5707964f, glm::vec3(1.f, 0.f, 0.f));  // -Z turned to point down
        vpl::GlbNode camera;
        camera.camera = 0;
        camera.translation = glm::vec3(0.f, 1.5f, 1.8f);
        s.nodes = {room, light, camera};
        return vpl::loadGlbFromMemory(vpl::writeGlb(s), "fuzz-scene.glb");
    }();
    return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const vpl::Scene& scene = fuzzScene();
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const vpl::Config config = vpl::parseConfigText(text, "fuzz.yaml", "/fuzz");
        // A few frames rather than validateConfigAgainstScene, which resolves
        // every frame: a valid config may ask for millions.
        const vpl::FrameRange& f = config.frames;
        for (int frame : {f.start, f.start + (f.end - f.start) / 2, f.end}) (void)vpl::resolveFrame(scene, config, frame);
    } catch (const vpl::InputError&) {
        // The expected outcome for most inputs.
    }
    return 0;
}
