// libFuzzer target: any text through the YAML config parser and, when it
// parses, through the checks and frame resolution a render runs first, against
// a small scene that has a spot light "Spot" and a camera "ShowcaseCam" (the
// names docs/config.md uses), so overrides can resolve. A first line
// "# overrides: --mode pooled --vpls 16 ..." (a YAML comment, so the config's
// lines and columns stay as they are) applies command-line options on top, as
// `vplpool render CONFIG --mode ...` does, and the pool that the settings ask
// for is built. Bad input must be an InputError; anything else is a finding.
#include "io/formats/config_yaml.h"
#include "io/formats/glb_writer.h"
#include "io/formats/gltf_loader.h"
#include "pipeline/error.h"
#include "pipeline/frame.h"
#include "pipeline/procedural.h"
#include "pipeline/vpl.h"
#include "run/config_overrides.h"

#include <climits>
#include <cstddef>
#include <cstdlib>
#include <cstdint>
#include <sstream>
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

// The options of a first line "# overrides: --OPTION VALUE ...": those that do
// not touch the file system. An unknown option or a missing value ends the list.
vpl::ConfigOverrides overridesOf(const std::string& text) {
    vpl::ConfigOverrides o;
    static const std::string kPrefix = "# overrides:";
    if (text.compare(0, kPrefix.size(), kPrefix) != 0) return o;
    std::istringstream line(text.substr(kPrefix.size(), text.find('\n') - kPrefix.size()));
    std::string option, value;
    while (line >> option >> value) {
        if (option == "--mode") o.mode = value;
        else if (option == "--frames") o.frames = value;
        else if (option == "--resolution") o.resolution = value;
        else if (option == "--seed") o.seed = value;
        else if (option == "--backend") o.backend = value;
        else if (option == "--vpls" || option == "--turntable" || option == "--interleave" ||
                 option == "--near-field-rays") {
            // CLI11 reads these as int: a value that is not one is its usage error, not ours.
            char* end = nullptr;
            const long n = std::strtol(value.c_str(), &end, 10);
            if (*end != '\0' || n < INT_MIN || n > INT_MAX) break;
            (option == "--vpls"         ? o.vpls
             : option == "--turntable"  ? o.turntable
             : option == "--interleave" ? o.interleave
                                        : o.nearFieldRays) = int(n);
        } else break;
    }
    return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const vpl::Scene& scene = fuzzScene();
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        vpl::Config config = vpl::parseConfigText(text, "fuzz.yaml", "/fuzz");
        vpl::applyOverrides(config, overridesOf(text), "fuzz.yaml");
        if (config.render.mode == vpl::RenderMode::Pooled) {
            // What the renderer builds from the settings (gpu/vpl_lighting.cpp).
            vpl::PoolSettings pool;
            pool.capacity = config.render.poolCapacity();
            pool.minRemoved = config.render.poolMinRemoved;
            pool.maxAdded = config.render.poolMaxAdded;
            vpl::VplPool check(pool);
        }
        // A few frames rather than validateConfigAgainstScene, which resolves
        // every frame: a valid config may ask for millions.
        const vpl::FrameRange& f = config.frames;
        for (int frame : {f.start, f.start + (f.end - f.start) / 2, f.end}) (void)vpl::resolveFrame(scene, config, frame);
    } catch (const vpl::InputError&) {
        // The expected outcome for most inputs.
    }
    return 0;
}
