// YAML configs: every field parses to what the file says, every kind of bad
// input is an InputError at the offending node's 1-based line and column, and
// relative paths resolve against the config's folder.
#include "io/formats/config_yaml.h"

#include "io/formats/scene_source.h"
#include "pipeline/frame.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace vpl {
namespace {

constexpr float kDeg = 0.017453292519943295f;

Config parse(const std::string& text, const std::string& baseDir = "/cfg") {
    return parseConfigText(text, "test.yaml", baseDir);
}

// Every field set to a value different from its default, so a field the
// parser drops (or swaps) shows up.
const char* kFullConfig = R"(# all keys
scene: scenes/room.glb
camera:
  position: [1, 2, 3]
  target: [0, 0.5, -1]
  up: [0, 1, 0.25]
  fov_deg: 40
  near: 0.05
  far: 100
gltf_lights: false
lights:
  - gltf: Spot
    intensity: 40
    color: [1, 0.5, 0.25]
    inner_cone_deg: 10
    outer_cone_deg: 20
  - name: key
    type: spot
    position: [0, 3, 2]
    target: [0, 0, 0]
    color: [1, 0.9, 0.8]
    intensity: 120
    range: 7.5
    inner_cone_deg: 20
    outer_cone_deg: 35
    path:
      interpolation: catmull_rom
      keys:
        - {time: 0.0, position: [-1, 3, 2], target: [0, 0, 0]}
        - {time: 1.0, position: [0, 3.5, 2]}
        - {time: 2.0, position: [1, 3, 2], intensity: 80, color: [0.5, 0.5, 1]}
  - name: sun
    type: directional
    direction: [0, -1, -1]
    intensity: 3
frames: {start: 2, end: 47, fps: 30}
resolution: [320, 200]
render:
  mode: pooled
  backend: osmesa
  exposure_ev: -1.5
  tonemap: reinhard
  shadow_map_size: 512
  shadow_filter_radius: 2.5
  background: [0.1, 0.2, 0.3]
  seed: 18446744073709551615
  interleave: 3
  near_field_rays: 16
output:
  folder: out/full
  pattern: "img_%05d"
  png: false
  exr: true
)";

TEST(Config, FullConfigParsesEveryField) {
    Config c = parse(kFullConfig);
    EXPECT_EQ(c.sourcePath, "test.yaml");
    EXPECT_EQ(c.scenePath, "/cfg/scenes/room.glb");
    EXPECT_EQ(c.sceneWhere.line, 2);
    EXPECT_EQ(c.sceneWhere.column, 8);

    EXPECT_EQ(c.camera.kind, CameraSpec::Kind::LookAt);
    EXPECT_EQ(c.camera.position, glm::vec3(1, 2, 3));
    EXPECT_EQ(c.camera.target, glm::vec3(0, 0.5f, -1));
    EXPECT_EQ(c.camera.up, glm::vec3(0, 1, 0.25f));
    EXPECT_FLOAT_EQ(c.camera.yfovRad, 40 * kDeg);
    ASSERT_TRUE(c.camera.znear && c.camera.zfar);
    EXPECT_FLOAT_EQ(*c.camera.znear, 0.05f);
    EXPECT_FLOAT_EQ(*c.camera.zfar, 100.f);
    EXPECT_EQ(c.camera.where.line, 4);
    EXPECT_EQ(c.camera.where.column, 3);

    EXPECT_FALSE(c.gltfLights);
    ASSERT_EQ(c.lights.size(), 3u);
    const LightSpec& over = c.lights[0];
    EXPECT_TRUE(over.overridesGltf);
    EXPECT_EQ(over.name, "Spot");
    EXPECT_FALSE(over.type);
    EXPECT_FALSE(over.position);
    EXPECT_FLOAT_EQ(over.intensity.value(), 40.f);
    EXPECT_EQ(over.color.value(), glm::vec3(1, 0.5f, 0.25f));
    EXPECT_FLOAT_EQ(over.innerConeRad.value(), 10 * kDeg);
    EXPECT_FLOAT_EQ(over.outerConeRad.value(), 20 * kDeg);
    EXPECT_EQ(over.where.line, 12);  // the gltf name, for "no such light" errors
    EXPECT_EQ(over.where.column, 11);

    const LightSpec& key = c.lights[1];
    EXPECT_FALSE(key.overridesGltf);
    EXPECT_EQ(key.name, "key");
    EXPECT_EQ(key.type.value(), LightType::Spot);
    EXPECT_EQ(key.position.value(), glm::vec3(0, 3, 2));
    EXPECT_EQ(key.target.value(), glm::vec3(0, 0, 0));
    EXPECT_FALSE(key.direction);
    EXPECT_EQ(key.color.value(), glm::vec3(1, 0.9f, 0.8f));
    EXPECT_FLOAT_EQ(key.intensity.value(), 120.f);
    EXPECT_FLOAT_EQ(key.range.value(), 7.5f);
    EXPECT_FLOAT_EQ(key.innerConeRad.value(), 20 * kDeg);
    EXPECT_FLOAT_EQ(key.outerConeRad.value(), 35 * kDeg);
    EXPECT_EQ(key.where.line, 17);
    EXPECT_EQ(key.where.column, 5);
    const LightPath& p = key.path;
    EXPECT_EQ(p.position.interpolation, Interpolation::CatmullRom);
    EXPECT_EQ(p.intensity.interpolation, Interpolation::CatmullRom);
    EXPECT_EQ(p.position.timesSec, (std::vector<float>{0.f, 1.f, 2.f}));
    EXPECT_EQ(p.position.values,
              (std::vector<glm::vec3>{glm::vec3(-1, 3, 2), glm::vec3(0, 3.5f, 2), glm::vec3(1, 3, 2)}));
    EXPECT_EQ(p.target.timesSec, (std::vector<float>{0.f}));
    EXPECT_EQ(p.target.values, (std::vector<glm::vec3>{glm::vec3(0)}));
    EXPECT_TRUE(p.direction.empty());
    EXPECT_EQ(p.intensity.timesSec, (std::vector<float>{2.f}));
    EXPECT_EQ(p.intensity.values, (std::vector<float>{80.f}));
    EXPECT_EQ(p.color.values, (std::vector<glm::vec3>{glm::vec3(0.5f, 0.5f, 1)}));

    const LightSpec& sun = c.lights[2];
    EXPECT_EQ(sun.type.value(), LightType::Directional);
    EXPECT_EQ(sun.direction.value(), glm::vec3(0, -1, -1));
    EXPECT_TRUE(sun.path.position.empty());

    EXPECT_EQ(c.frames.start, 2);
    EXPECT_EQ(c.frames.end, 47);
    EXPECT_FLOAT_EQ(c.frames.fps, 30.f);
    EXPECT_EQ(c.width, 320);
    EXPECT_EQ(c.height, 200);

    EXPECT_EQ(c.render.mode, RenderMode::Pooled);
    EXPECT_EQ(c.render.backend, Backend::OSMesa);
    EXPECT_FLOAT_EQ(c.render.exposureEv, -1.5f);
    EXPECT_EQ(c.render.toneMap, ToneMap::Reinhard);
    EXPECT_EQ(c.render.shadowMapSize, 512);
    EXPECT_FLOAT_EQ(c.render.shadowFilterRadius, 2.5f);
    EXPECT_EQ(c.render.background, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(c.render.seed, 18446744073709551615ull);
    EXPECT_EQ(c.render.interleave, 3);
    EXPECT_EQ(c.render.nearFieldRays, 16);

    EXPECT_EQ(c.output.folder, "/cfg/out/full");
    EXPECT_EQ(c.output.pattern, "img_%05d");
    EXPECT_FALSE(c.output.png);
    EXPECT_TRUE(c.output.exr);
}

TEST(Config, MinimalConfigKeepsDefaults) {
    Config c = parse("scene: generated:relic_room\n");
    Config d;
    EXPECT_EQ(c.scenePath, "generated:relic_room");
    EXPECT_EQ(c.animation.spec, "all");
    const Config walk = parse("scene: generated:relic_room\nanimation: Walk\n");
    EXPECT_EQ(walk.animation.spec, "Walk");
    EXPECT_EQ(walk.animation.where.line, 2);
    EXPECT_EQ(c.camera.kind, CameraSpec::Kind::Auto);
    EXPECT_TRUE(c.gltfLights);
    EXPECT_TRUE(c.lights.empty());
    EXPECT_EQ(c.frames.start, 0);
    EXPECT_EQ(c.frames.end, 0);
    EXPECT_EQ(c.width, d.width);
    EXPECT_EQ(c.render.mode, RenderMode::Pooled);
    EXPECT_EQ(c.render.shadowMapSize, d.render.shadowMapSize);
    EXPECT_EQ(c.render.interleave, d.render.interleave);
    EXPECT_EQ(c.render.nearFieldRays, 0);  // off unless a config asks for it
    EXPECT_EQ(c.output.pattern, d.output.pattern);
    EXPECT_EQ(c.output.folder, "/cfg/out");
    EXPECT_TRUE(c.output.png);
}

TEST(Config, FrameCountAndOtherShortForms) {
    Config c = parse("scene: a.glb\nframes: 48\nresolution: 64\ncamera:\n  gltf: Cam\n  near: 0.1\n");
    EXPECT_EQ(c.frames.start, 0);
    EXPECT_EQ(c.frames.end, 47);
    EXPECT_EQ(c.frames.count(), 48);
    EXPECT_EQ(c.width, 64);
    EXPECT_EQ(c.height, 64);
    EXPECT_EQ(c.camera.kind, CameraSpec::Kind::Gltf);
    EXPECT_EQ(c.camera.gltfName, "Cam");
    EXPECT_EQ(c.camera.where.line, 5);  // the name, for "no such camera" errors
    EXPECT_EQ(c.camera.where.column, 9);
    EXPECT_FLOAT_EQ(c.camera.znear.value(), 0.1f);
    // Booleans in the YAML 1.1 spellings yaml-cpp users expect.
    EXPECT_FALSE(parse("scene: a.glb\ngltf_lights: no\n").gltfLights);
    // lights: studio asks for the automatic key, fill and rim (pipeline/studio_rig.h).
    const Config studio = parse("scene: a.glb\nlights: studio\n");
    EXPECT_TRUE(studio.studioLights);
    EXPECT_TRUE(studio.lights.empty());
    EXPECT_FALSE(parse("scene: a.glb\n").studioLights);
    // background: transparent (frames with alpha) or a colour.
    const Config clear = parse("scene: a.glb\nrender: {background: transparent}\n");
    EXPECT_TRUE(clear.render.transparentBackground);
    EXPECT_EQ(clear.render.background, glm::vec3(0.f));
    EXPECT_FALSE(parse("scene: a.glb\nrender: {background: [1, 0, 0]}\n").render.transparentBackground);
    // Mode names the renderer does not implement yet still parse.
    EXPECT_EQ(parse("scene: a.glb\nrender: {mode: allsm}\n").render.mode, RenderMode::AllSm);
    EXPECT_EQ(parse("scene: a.glb\nrender: {mode: rsm}\n").render.mode, RenderMode::Rsm);
    // One VPL is in the range; without a pool (rsm) the default unpooled count does not matter.
    EXPECT_EQ(parse("scene: a.glb\nrender: {vpls: 1, unpooled_vpls: 0}\n").render.poolCapacity(), 1);
    const Config rsm16 = parse("scene: a.glb\nrender: {mode: rsm, vpls: 16}\n");
    EXPECT_EQ(rsm16.render.vplCount, 16);
    EXPECT_EQ(rsm16.render.vplCountWhere.line, 2);  // for --mode pooled on top
    EXPECT_EQ(rsm16.render.vplCountWhere.column, 27);
    EXPECT_EQ(parse("scene: a.glb\noutput: {pattern: \"f%d_100%%\"}\n").output.pattern, "f%d_100%%");
    // Blender's and Nuke's # padding and {frame}, as the printf form; a % in them is literal.
    auto pattern = [&](const char* p) {
        return parse(std::string("scene: a.glb\noutput: {pattern: \"") + p + "\"}\n").output.pattern;
    };
    EXPECT_EQ(pattern("shot_####"), "shot_%04d");
    EXPECT_EQ(pattern("#_100%"), "%d_100%%");
    EXPECT_EQ(pattern("take{frame}"), "take%d");
    EXPECT_EQ(pattern("take_{frame:05}_v2"), "take_%05d_v2");
    // A duplicated key time in a path is allowed: it makes a jump.
    Config jump = parse(
        "scene: a.glb\nlights:\n  - {name: l, type: point, path: {interpolation: step, keys: "
        "[{time: 0, intensity: 1}, {time: 1, intensity: 2}, {time: 1, intensity: 5}]}}\n");
    EXPECT_EQ(jump.lights[0].path.intensity.eval(1.f), 5.f);
    EXPECT_EQ(jump.lights[0].path.intensity.interpolation, Interpolation::Step);
}

// Frame steps and lists in the config, in --frames' syntax (docs/config.md#frames).
TEST(Config, FramesTakeStepsAndLists) {
    const Config step = parse("scene: a.glb\nframes: {start: 0, end: 99, step: 5, fps: 30}\n");
    EXPECT_EQ(step.frames.start, 0);
    EXPECT_EQ(step.frames.end, 95);  // the last frame the step reaches
    EXPECT_EQ(step.frames.count(), 20);
    EXPECT_EQ(step.frames.at(3), 15);
    EXPECT_FLOAT_EQ(step.frames.fps, 30.f);
    EXPECT_EQ(step.frames.picked, parse("scene: a.glb\nframes: 0-99:5\n").frames.picked);
    EXPECT_TRUE(parse("scene: a.glb\nframes: {start: 2, end: 9, step: 1}\n").frames.picked.empty());
    const Config list = parse("scene: a.glb\nframes: 1,5,10-12\n");
    EXPECT_EQ(list.frames.picked, (std::vector<int>{1, 5, 10, 11, 12}));
    EXPECT_EQ(list.frames.start, 1);
    EXPECT_EQ(list.frames.end, 12);
    const Config pick = parse("scene: a.glb\nframes: {pick: \"3,7\", fps: 12}\n");
    EXPECT_EQ(pick.frames.picked, (std::vector<int>{3, 7}));
    EXPECT_FLOAT_EQ(pick.frames.fps, 12.f);
    const Config one = parse("scene: a.glb\nframes: {pick: \"7\"}\n");  // frame 7, not a count of 7
    EXPECT_EQ(one.frames.start, 7);
    EXPECT_EQ(one.frames.end, 7);
    // A turntable over a stepped range turns once from the first frame to the last.
    const Config tt = parse("scene: a.glb\nframes: {start: 0, end: 71, step: 6}\nturntable:\n");
    EXPECT_EQ(tt.turntable.periodFrames, 72.0);
}

TEST(Config, TurntableDefaultsToOneRevolutionOverTheRange) {
    // frames 10..33 at 12 fps: one revolution over the 24 frames, starting at frame 10.
    const Config c = parse("scene: a.glb\nturntable:\nframes: {start: 10, end: 33, fps: 12}\n");
    EXPECT_TRUE(c.turntable.enabled);
    EXPECT_EQ(c.turntable.periodFrames, 24.0);
    EXPECT_EQ(c.turntable.startFrame, 10);
    EXPECT_EQ(c.turntable.axis, glm::vec3(0, 1, 0));
    EXPECT_FALSE(c.turntable.pivot);
    EXPECT_EQ(c.turntable.angleRad(10), 0.0);
    EXPECT_EQ(c.turntable.angleRad(34), 0.0);  // the frame after the last: the loop closes
    EXPECT_NEAR(c.turntable.angleRad(16), 3.14159265358979 / 2, 1e-12);
    const Config d = parse("scene: a.glb\nturntable: {period_s: 4, start_deg: 90, axis: [0, 0, 2], pivot: [1, 2, 3]}\n");
    EXPECT_EQ(d.turntable.periodFrames, 96.0);  // 4 s at the default 24 fps
    EXPECT_FLOAT_EQ(d.turntable.startRad, 90.f * kDeg);
    EXPECT_EQ(d.turntable.axis, glm::vec3(0, 0, 1));
    EXPECT_EQ(d.turntable.pivot.value(), glm::vec3(1, 2, 3));
    EXPECT_FALSE(parse("scene: a.glb\n").turntable.enabled);
}

// A camera path: position keyed, target static, fov keyed; the interpolation
// applies to every track; static up kept and marked as given.
TEST(Config, CameraPathKeysTheLookAtCamera) {
    Config c = parse("scene: a.glb\ncamera:\n  target: [0, 1, 0]\n  up: [0, 1, 0]\n  path:\n    interpolation: catmull_rom\n"
                     "    keys:\n      - {time: 0, position: [0, 1, 5], fov_deg: 40}\n"
                     "      - {time: 2, position: [5, 1, 0]}\n      - {time: 4, position: [0, 1, -5], fov_deg: 20}\n");
    EXPECT_EQ(c.camera.kind, CameraSpec::Kind::LookAt);
    EXPECT_TRUE(c.camera.upGiven);
    EXPECT_EQ(c.camera.target, glm::vec3(0, 1, 0));
    const CameraPath& p = c.camera.path;
    EXPECT_EQ(p.where.line, 6);
    ASSERT_EQ(p.position.timesSec, (std::vector<float>{0.f, 2.f, 4.f}));
    EXPECT_EQ(p.position.values[1], glm::vec3(5, 1, 0));
    EXPECT_EQ(p.position.interpolation, Interpolation::CatmullRom);
    ASSERT_EQ(p.yfovRad.timesSec, (std::vector<float>{0.f, 4.f}));
    EXPECT_FLOAT_EQ(p.yfovRad.values[1], 20 * kDeg);
    EXPECT_TRUE(p.target.empty());
    EXPECT_TRUE(p.up.empty());
    // A path alone (position and target keyed) is a look-at camera too.
    Config keyed = parse("scene: a.glb\ncamera:\n  path: {keys: [{time: 0, position: [0, 0, 1], target: [0, 0, 0]}]}\n");
    EXPECT_EQ(keyed.camera.kind, CameraSpec::Kind::LookAt);
    EXPECT_FALSE(keyed.camera.upGiven);
}

TEST(Config, RelativePathsResolveAgainstConfigFolder) {
    EXPECT_EQ(parse("scene: ../scenes/a.glb\noutput: {folder: ../out/x}\n", "/repo/configs").scenePath,
              "/repo/scenes/a.glb");
    EXPECT_EQ(parse("scene: a.glb\noutput: {folder: ../out/x}\n", "/repo/configs").output.folder, "/repo/out/x");
    EXPECT_EQ(parse("scene: /abs/b.gltf\noutput: {folder: /tmp/o}\n", "/repo/configs").scenePath, "/abs/b.gltf");
    EXPECT_EQ(parse("scene: /abs/b.gltf\noutput: {folder: /tmp/o}\n", "/repo/configs").output.folder, "/tmp/o");
    EXPECT_EQ(parse("scene: generated:relic_room\n", "/repo/configs").scenePath, "generated:relic_room");
    EXPECT_EQ(parse("scene: ./a.glb\n", "").scenePath, "a.glb");  // no folder: relative to the working dir
    EXPECT_EQ(parse("scene: a.glb\n", "configs").scenePath, "configs/a.glb");
}

// effects: all is the default (nothing skipped, as before the setting existed);
// each form parses to what it says, and effects_probe's keys each land.
TEST(Config, EffectsSettingParsesEveryForm) {
    const Config def = parse("scene: a.glb\n");
    EXPECT_EQ(def.effects.choice, EffectsSettings::Choice::All);
    EXPECT_EQ(def.effects.probeSize, 64);
    const Config a = parse("scene: a.glb\neffects: auto\neffects_probe: {size: 32, max_mean_de00: 0.25, max_p95_de00: 2}\n");
    EXPECT_EQ(a.effects.choice, EffectsSettings::Choice::Auto);
    EXPECT_EQ(a.effects.probeSize, 32);
    EXPECT_DOUBLE_EQ(a.effects.maxMeanDe00, 0.25);
    EXPECT_DOUBLE_EQ(a.effects.maxP95De00, 2.0);
    EXPECT_EQ(a.effects.where.line, 2);
    const Config list = parse("scene: a.glb\neffects: [volumes]\n");
    EXPECT_EQ(list.effects.choice, EffectsSettings::Choice::List);
    EXPECT_FALSE(list.effects.listIndirect);
    EXPECT_TRUE(list.effects.listVolumes);
    const Config none = parse("scene: a.glb\neffects: []\n");
    EXPECT_EQ(none.effects.choice, EffectsSettings::Choice::List);
    EXPECT_FALSE(none.effects.listIndirect || none.effects.listVolumes);
    EXPECT_EQ(parse("scene: a.glb\neffects: all\n").effects.choice, EffectsSettings::Choice::All);
}

// Where the first occurrence of `needle` starts in `text`, 1-based.
std::pair<int, int> posOf(const std::string& text, const std::string& needle) {
    std::size_t at = text.find(needle);
    if (at == std::string::npos) return {-1, -1};
    int line = 1, column = 1;
    for (std::size_t i = 0; i < at; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return {line, column};
}

struct BadCase {
    const char* what;
    std::string yaml;
    std::string at;       // the error's position is where this text first starts
    std::string message;  // part of the message
};

// One case per kind of error. Each wraps the problem in otherwise valid
// config so that only the named fault can fail it.
const BadCase kBadCases[] = {
    {"turntable period", "scene: a.glb\nturntable:\n  period_s: 0\n", "0\n", "turntable.period_s: must be in (0"},
    {"turntable axis", "scene: a.glb\nturntable: {axis: [0, 0, 0]}\n", "[0, 0, 0]", "turntable.axis"},
    {"turntable key", "scene: a.glb\nturntable: {speed: 2}\n", "speed", "allowed keys: period_s, start_deg, axis, pivot"},
    {"unknown top-level key", "scene: a.glb\nscenes: b.glb\n", "scenes:", "allowed keys: scene, animation, camera"},
    {"unknown nested key", "scene: a.glb\nrender:\n  mode: direct\n  exposure: 1\n", "exposure:",
     "unknown key 'exposure' in render; allowed keys: mode, backend, exposure_ev"},
    {"unknown light key", "scene: a.glb\nlights:\n  - name: a\n    type: spot\n    colour: [1, 1, 1]\n", "colour",
     "allowed keys: gltf, name, type"},
    {"string for number", "scene: a.glb\nrender:\n  exposure_ev: bright\n", "bright",
     "render.exposure_ev: expected a number or auto, got 'bright'"},
    {"quoted number", "scene: a.glb\nrender:\n  shadow_map_size: \"512\"\n", "\"512\"", "expected an integer"},
    {"float for integer", "scene: a.glb\nresolution: [256.5, 256]\n", "256.5", "resolution[0]: expected an integer"},
    {"map for number", "scene: a.glb\nlights:\n  - {name: a, type: point, intensity: {x: 1}}\n", "{x: 1}",
     "expected a number, got a map"},
    {"vec3 with 2 elements", "scene: a.glb\ncamera:\n  position: [0, 1]\n  target: [0, 0, 0]\n", "[0, 1]",
     "camera.position: expected [x, y, z] (3 numbers), got a list of 2"},
    {"vec3 as scalar", "scene: a.glb\nlights:\n  - {name: a, type: point, position: 3}\n", "3}", "expected [x, y, z]"},
    {"nan", "scene: a.glb\nlights:\n  - name: a\n    type: point\n    intensity: .nan\n", ".nan",
     "lights[0].intensity: must be a finite number"},
    {"inf in vector", "scene: a.glb\nrender:\n  background: [0, .inf, 0]\n", ".inf", "render.background[1]: must be a finite"},
    {"overflow to inf", "scene: a.glb\nframes: {fps: 1e999}\n", "1e999", "must be a finite number"},
    {"resolution 0", "scene: a.glb\nresolution: [0, 256]\n", "0, 256", "resolution[0]: must be in 1..16384, got 0"},
    {"resolution too big", "scene: a.glb\nresolution: [256, 16385]\n", "16385", "must be in 1..16384"},
    {"resolution wrong length", "scene: a.glb\nresolution: [256, 256, 3]\n", "[256", "expected [width, height]"},
    {"fps zero", "scene: a.glb\nframes: {start: 0, end: 4, fps: 0}\n", "0}", "frames.fps: must be in [0.0001, 1e+06], got 0"},
    {"fps negative", "scene: a.glb\nframes:\n  fps: -24\n", "-24", "frames.fps"},
    {"end before start", "scene: a.glb\nframes: {start: 10, end: 5}\n", "5}", "must not be before frames.start (10)"},
    {"frame count zero", "scene: a.glb\nframes: 0\n", "0", "frames: must be in 1.."},
    {"negative intensity", "scene: a.glb\nlights:\n  - {gltf: Spot, intensity: -2}\n", "-2", "must be in [0"},
    {"negative colour", "scene: a.glb\nlights:\n  - {gltf: Spot, color: [1, -0.1, 1]}\n", "-0.1", "must be >= 0"},
    {"outer cone above 90", "scene: a.glb\nlights:\n  - {name: s, type: spot, outer_cone_deg: 95}\n", "95",
     "outer_cone_deg: must be in (0, 90]"},
    {"outer cone zero", "scene: a.glb\nlights:\n  - {name: s, type: spot, outer_cone_deg: 0}\n", "0}", "(0, 90]"},
    {"inner cone negative", "scene: a.glb\nlights:\n  - {gltf: Spot, inner_cone_deg: -5}\n", "-5", "[0, 90]"},
    {"inner above outer", "scene: a.glb\nlights:\n  - {name: s, type: spot, inner_cone_deg: 30, outer_cone_deg: 20}\n",
     "30", "inner_cone_deg: must not exceed outer_cone_deg"},
    {"inner above default outer", "scene: a.glb\nlights:\n  - {name: s, type: spot, inner_cone_deg: 50}\n", "50",
     "the default"},
    {"cone on point light", "scene: a.glb\nlights:\n  - {name: p, type: point, outer_cone_deg: 30}\n", "30",
     "only spot lights have cones"},
    {"shadow map too small", "scene: a.glb\nrender: {shadow_map_size: 8}\n", "8}", "must be in 16..8192, got 8"},
    {"shadow map too big", "scene: a.glb\nrender: {shadow_map_size: 16384}\n", "16384", "16..8192"},
    {"keys not sorted",
     "scene: a.glb\nlights:\n  - name: a\n    type: point\n    path:\n      keys:\n        - {time: 2, intensity: 1}\n"
     "        - {time: 1, intensity: 2}\n",
     "1, intensity: 2", "keys must be sorted by time: 1 comes after 2"},
    {"key without property",
     "scene: a.glb\nlights:\n  - name: a\n    type: point\n    path:\n      keys:\n        - {time: 0, intensity: 1}\n"
     "        - time: 1\n",
     "time: 1", "keys[1]: sets no property"},
    {"key without time", "scene: a.glb\nlights:\n  - {name: a, type: point, path: {keys: [{intensity: 1}]}}\n",
     "{intensity", "needs time"},
    {"empty keys", "scene: a.glb\nlights:\n  - {name: a, type: point, path: {keys: []}}\n", "[]", "non-empty list"},
    {"path mixing target and direction",
     "scene: a.glb\nlights:\n  - name: a\n    type: spot\n    path:\n      keys:\n"
     "        - {time: 0, target: [0, 0, 0]}\n        - {time: 1, direction: [0, -1, 0]}\n",
     "[0, -1, 0]", "either target or direction"},
    {"unknown interpolation", "scene: a.glb\nlights:\n  - name: a\n    type: point\n    path:\n      interpolation: cubic\n"
     "      keys: [{time: 0, intensity: 1}]\n",
     "cubic", "unknown interpolation 'cubic'; expected step | linear | catmull_rom"},
    {"unknown mode", "scene: a.glb\nrender:\n  mode: pathtrace\n", "pathtrace", "expected direct | rsm | pooled | allsm"},
    {"unknown backend", "scene: a.glb\nrender:\n  backend: vulkan\n", "vulkan", "expected auto | egl | osmesa"},
    {"unknown tonemap", "scene: a.glb\nrender:\n  tonemap: filmic\n", "filmic", "expected aces | reinhard | clamp"},
    {"ocio without its view", "scene: a.glb\nrender:\n  ocio: {config: a.ocio, display: sRGB}\n", "{config",
     "render.ocio needs `view`"},
    {"unknown ocio key", "scene: a.glb\nrender:\n  ocio: {config: a.ocio, display: d, view: v, look: x}\n", "look",
     "unknown key 'look'"},
    {"unknown light type", "scene: a.glb\nlights:\n  - {name: a, type: area}\n", "area", "unknown light type 'area'"},
    {"duplicate top-level key", "scene: a.glb\nresolution: 64\nscene: b.glb\n", "scene: b", "duplicate key 'scene' (first at line 1)"},
    {"duplicate nested key", "scene: a.glb\noutput:\n  png: true\n  png: false\n", "png: false", "duplicate key 'output.png'"},
    {"pattern without conversion", "scene: a.glb\noutput:\n  pattern: frame\n", "frame", "exactly one integer conversion"},
    {"pattern with two conversions", "scene: a.glb\noutput:\n  pattern: \"f%d_%d\"\n", "\"f%d", "with 2"},
    {"pattern with string conversion", "scene: a.glb\noutput:\n  pattern: \"f%s\"\n", "\"f%s", "exactly one integer conversion"},
    {"pattern with folder", "scene: a.glb\noutput:\n  pattern: \"a/f%d\"\n", "\"a/f", "without folders"},
    {"pattern with extension", "scene: a.glb\noutput:\n  pattern: \"f%04d.png\"\n", "\"f%04d", "extension"},
    // printf stops at a NUL: "a\0b%d" named every frame a.png, one file overwritten per frame.
    {"pattern with # and {frame}", "scene: a.glb\noutput:\n  pattern: \"f{frame}_##\"\n", "\"f{", "both # and {frame}"},
    {"pattern with two # runs", "scene: a.glb\noutput:\n  pattern: \"##_##\"\n", "\"##", "exactly once, got \"##_##\" with 2"},
    {"pattern with a space-padded {frame}", "scene: a.glb\noutput:\n  pattern: \"f{frame:4}\"\n", "\"f{",
     "expected {frame} or {frame:04}"},
    {"pattern with # and a folder", "scene: a.glb\noutput:\n  pattern: \"a/####\"\n", "\"a/", "output.folder), got \"a/####\""},
    {"pattern with NUL", "scene: a.glb\noutput:\n  pattern: \"a\\0b%d\"\n", "\"a\\0", "control characters (0x00 at character 2)"},
    {"pattern with newline", "scene: a.glb\noutput:\n  pattern: \"f\\n%d\"\n", "\"f\\n", "control characters (0x0a"},
    {"bool wrong", "scene: a.glb\noutput:\n  exr: maybe\n", "maybe", "output.exr: expected true or false"},
    {"missing scene", "resolution: 64\n", "resolution", "missing key 'scene'"},
    {"scene without value", "scene:\nresolution: 64\n", "scene:", "scene: has no value"},
    {"generated without name", "scene: \"generated:\"\n", "\"generated:\"", "needs a generator name"},
    {"new light without type", "scene: a.glb\nlights:\n  - name: key\n    intensity: 3\n", "name: key", "needs type"},
    {"gltf and name", "scene: a.glb\nlights:\n  - gltf: Spot\n    name: key\n", "name: key", "either gltf"},
    {"target and direction", "scene: a.glb\nlights:\n  - {name: a, type: spot, target: [0, 0, 0], direction: [0, 0, -1]}\n",
     "[0, 0, -1]", "direction: cannot be combined with target"},
    {"zero direction", "scene: a.glb\nlights:\n  - {name: a, type: spot, direction: [0, 0, 0]}\n", "[0, 0, 0]",
     "must not be the zero vector"},
    {"light target at position", "scene: a.glb\nlights:\n  - {name: a, type: spot, position: [1, 2, 3], target: [1, 2, 3]}\n",
     "[1, 2, 3]}", "must differ from the light's position"},
    {"two overrides of one light", "scene: a.glb\nlights:\n  - {gltf: Spot, intensity: 1}\n  - {gltf: Spot, intensity: 2}\n",
     "Spot, intensity: 2", "already overridden at line 3"},
    {"lights not a list", "scene: a.glb\nlights: {name: a}\n", "{name", "expected a list of lights"},
    {"camera gltf with position", "scene: a.glb\ncamera:\n  gltf: Cam\n  position: [0, 0, 0]\n", "position",
     "cannot be combined with camera.gltf"},
    {"camera target at position", "scene: a.glb\ncamera:\n  position: [1, 1, 1]\n  target: [1.0, 1, 1]\n", "[1.0",
     "camera.target: must differ"},
    {"camera target missing", "scene: a.glb\ncamera:\n  position: [1, 1, 1]\n", "position", "needs target"},
    {"camera up parallel", "scene: a.glb\ncamera:\n  position: [0, 5, 0]\n  target: [0, 0, 0]\n  up: [0, 2, 0]\n",
     "[0, 2, 0]", "parallel"},
    {"camera fov out of range", "scene: a.glb\ncamera: {position: [0, 0, 1], target: [0, 0, 0], fov_deg: 180}\n", "180",
     "fov_deg: must be in (0, 179]"},
    {"camera far before near", "scene: a.glb\ncamera:\n  near: 1\n  far: 0.5\n", "0.5", "greater than camera.near"},
    {"camera fov without look-at", "scene: a.glb\ncamera:\n  fov_deg: 30\n", "fov_deg", "needs camera.position"},
    {"top level not a map", "- scene: a.glb\n", "-", "expected a map of settings"},
    {"unknown key with an anchor", "base: &b {png: true}\n", "base", "unknown key 'base'"},
    // Syntax errors sit where yaml-cpp notices them: here at the ':' that cannot
    // follow inside the unclosed flow map / after the tab.
    {"syntax error", "scene: a.glb\nrender: {mode: direct\nseed: 1\n", ": 1", "YAML syntax error"},
    {"tab indentation", "scene: a.glb\nrender:\n\tmode: direct\n", ": direct", "YAML syntax error"},
    // Every render setting out of its range, and values of the wrong kind.
    {"vpls zero", "scene: a.glb\nrender: {vpls: 0}\n", "0}", "render.vpls: must be in 1..4096, got 0"},
    {"vpls too many", "scene: a.glb\nrender: {vpls: 5000}\n", "5000", "render.vpls: must be in 1..4096"},
    {"unpooled not below vpls", "scene: a.glb\nrender: {vpls: 8, unpooled_vpls: 8}\n", "8}", "must be below vpls (8)"},
    // The default unpooled_vpls (32) leaves no pool: an internal error at run time before.
    {"vpls below the default unpooled", "scene: a.glb\nrender: {vpls: 16}\n", "16}",
     "render.vpls: 16 VPLs leave the pool no room in pooled mode: unpooled_vpls is 32 (the default)"},
    {"unpooled negative", "scene: a.glb\nrender: {unpooled_vpls: -1}\n", "-1", "render.unpooled_vpls: must be in 0..4096"},
    {"pool_min_removed negative", "scene: a.glb\nrender: {pool_min_removed: -2}\n", "-2", "render.pool_min_removed"},
    {"pool_max_added zero", "scene: a.glb\nrender: {pool_max_added: 0}\n", "0}", "render.pool_max_added: must be in 1..4096"},
    {"rsm_size too small", "scene: a.glb\nrender: {rsm_size: 4}\n", "4}", "render.rsm_size: must be in 8..2048"},
    {"vpl shadow map too big", "scene: a.glb\nrender: {vpl_shadow_map_size: 2048}\n", "2048", "must be in 4..1024"},
    {"indirect_clamp above 1", "scene: a.glb\nrender: {indirect_clamp: 1.5}\n", "1.5", "render.indirect_clamp: must be in [0, 1]"},
    {"reweight_cells zero", "scene: a.glb\nrender: {reweight_cells: 0}\n", "0}", "render.reweight_cells: must be in 1..256"},
    {"interleave zero", "scene: a.glb\nrender: {interleave: 0}\n", "0}", "render.interleave: must be in 1..8, got 0"},
    {"interleave too coarse", "scene: a.glb\nrender: {interleave: 9}\n", "9}", "render.interleave: must be in 1..8"},
    {"sweep interleave", "scene: a.glb\nsweep: {interleave: [1, 0]}\n", "0]", "sweep.interleave[1]: must be in 1..8"},
    {"near_field_rays negative", "scene: a.glb\nrender: {near_field_rays: -1}\n", "-1",
     "render.near_field_rays: must be in 0..64, got -1"},
    {"near_field_rays too many", "scene: a.glb\nrender: {near_field_rays: 65}\n", "65",
     "render.near_field_rays: must be in 0..64, got 65"},
    {"sweep near_field_rays", "scene: a.glb\nsweep: {near_field_rays: [0, 65]}\n", "65",
     "sweep.near_field_rays[1]: must be in 0..64, got 65"},
    {"tiled not a bool", "scene: a.glb\nrender: {tiled: 2}\n", "2}", "render.tiled: expected true or false, got '2'"},
    {"quoted bool", "scene: a.glb\ngltf_lights: \"false\"\n", "\"false\"", "expected true or false, got the string"},
    {"animation empty", "scene: a.glb\nanimation: \"\"\n", "\"\"", "animation: must not be empty"},
    {"animation a list", "scene: a.glb\nanimation: [0, 1]\n", "[0, 1]", "all, an animation's index or its name"},
    {"exposure out of range", "scene: a.glb\nrender: {exposure_ev: 65}\n", "65", "render.exposure_ev: must be in [-64, 64]"},
    {"filter radius negative", "scene: a.glb\nrender: {shadow_filter_radius: -1}\n", "-1", "render.shadow_filter_radius"},
    {"integer overflow", "scene: a.glb\nrender: {shadow_map_size: 99999999999999999999}\n", "9999", "is out of range"},
    {"seed fraction", "scene: a.glb\nrender: {seed: 1.5}\n", "1.5", "render.seed: expected a non-negative integer"},
    {"seed above 2^64", "scene: a.glb\nrender: {seed: 18446744073709551616}\n", "1844", "render.seed: is out of range"},
    {"float too big for float", "scene: a.glb\nlights:\n  - {name: a, type: point, position: [1e39, 0, 0]}\n", "1e39",
     "lights[0].position[0]: is too large"},
    {"section not a map", "scene: a.glb\nrender: 5\n", "5", "render: expected a map with keys mode, backend"},
    {"output not a map", "scene: a.glb\noutput: [a, b]\n", "[a", "output: expected a map with keys folder"},
    {"camera not a map", "scene: a.glb\ncamera: [0, 0, 1]\n", "[0", "camera: expected a map"},
    {"light not a map", "scene: a.glb\nlights: [5]\n", "5]", "lights[0]: expected a map"},
    {"background another word", "scene: a.glb\nrender: {background: clear}\n", "clear",
     "render.background: expected transparent, environment or [r, g, b] (linear radiance), got 'clear'"},
    {"lights another word", "scene: a.glb\nlights: studios\n", "studios",
     "lights: expected a list of lights or studio (the automatic key, fill and rim), got"},
    {"path not a map", "scene: a.glb\nlights:\n  - {name: a, type: point, path: [1]}\n", "[1]}", "lights[0].path: expected a map"},
    {"key not a map", "scene: a.glb\nlights:\n  - {name: a, type: point, path: {keys: [3]}}\n", "3]", "lights[0].path.keys[0]: expected a map"},
    {"keys not a list", "scene: a.glb\nlights:\n  - {name: a, type: point, path: {keys: {time: 0}}}\n", "{time",
     "expected a non-empty list of keys"},
    {"key time not a number", "scene: a.glb\nlights:\n  - {name: a, type: point, path: {keys: [{time: soon, intensity: 1}]}}\n",
     "soon", "keys[0].time: expected a number"},
    {"frames as a list", "scene: a.glb\nframes: [0, 10]\n", "[0", "frames: expected a frame count, a selection such as 0-99:5 or {start, end, step, fps}"},
    {"frame selection step 0", "scene: a.glb\nframes: 0-99:0\n", "0-99:0", "frames: '0-99:0': the step after ':' must be"},
    {"frame selection backwards", "scene: a.glb\nframes: {pick: \"1,9-3\"}\n", "\"1,9", "frames.pick: '9-3' (in '1,9-3'): the range ends"},
    {"frames step without end", "scene: a.glb\nframes: {start: 4, step: 2}\n", "2}", "frames.step: needs frames.end"},
    {"frames step zero", "scene: a.glb\nframes: {end: 9, step: 0}\n", "0}", "frames.step: must be in 1.."},
    {"frames pick with start", "scene: a.glb\nframes: {start: 3, pick: \"4,5\"}\n", "3,", "frames.start: cannot be given with frames.pick"},
    {"frames pick a list", "scene: a.glb\nframes: {pick: [1, 2]}\n", "[1", "frames.pick: expected a frame list"},
    {"frames negative start", "scene: a.glb\nframes: {start: -1}\n", "-1", "frames.start: must be in 0.."},
    // fps: a denormal made time_s 0 for every frame; 1e7 fps is no frame rate.
    {"fps denormal", "scene: a.glb\nframes: {end: 9, fps: 1e-45}\n", "1e-45", "frames.fps: must be in [0.0001, 1e+06]"},
    {"fps tiny", "scene: a.glb\nframes: {fps: 0.00001}\n", "0.00001", "frames.fps: must be in [0.0001, 1e+06]"},
    {"fps absurd", "scene: a.glb\nframes: {fps: 1e7}\n", "1e7", "frames.fps: must be in [0.0001, 1e+06]"},
    // Any open lower bound: a value a float cannot hold is not above 0 once converted.
    {"period denormal", "scene: a.glb\nturntable: {period_s: 1e-40}\n", "1e-40", "turntable.period_s: is too small"},
    {"too many frames", "scene: a.glb\nframes: {start: 0, end: 100000000}\n", "100000000",
     "frames.end: makes 100000001 frames; a run renders at most 10000000"},
    {"resolution as a map", "scene: a.glb\nresolution: {w: 64}\n", "{w", "expected [width, height]"},
    {"scene as a list", "scene: [a.glb]\n", "[a", "scene: expected a string, got a list of 1"},
    {"empty scene", "scene: \"\"\n", "\"\"", "scene: must not be empty"},
    {"empty folder", "scene: a.glb\noutput: {folder: \"\"}\n", "\"\"", "output.folder: must not be empty"},
    {"map key not a name", "scene: a.glb\n[1, 2]: x\n", "[1", "map keys must be plain names"},
    {"merge key", "scene: a.glb\nrender:\n  <<: {mode: direct}\n", "<<", "YAML merge keys are not supported"},
    {"fov negative", "scene: a.glb\ncamera: {position: [0, 0, 1], target: [0, 0, 0], fov_deg: -10}\n", "-10", "(0, 179]"},
    {"near zero", "scene: a.glb\ncamera: {near: 0}\n", "0}", "camera.near: must be in (0"},
    {"camera path with gltf", "scene: a.glb\ncamera:\n  gltf: Cam\n  path: {keys: [{time: 0, fov_deg: 30}]}\n", "path:",
     "camera.path cannot be combined with camera.gltf"},
    {"camera path without target", "scene: a.glb\ncamera:\n  path: {keys: [{time: 0, position: [0, 0, 1]}]}\n", "path:",
     "needs target as well as position (static or keyed in camera.path)"},
    {"camera path unknown key", "scene: a.glb\ncamera:\n  target: [0, 0, 0]\n  path: {keys: [{time: 0, position: [0, 0, 1], roll: 3}]}\n",
     "roll", "allowed keys: time, position, target, up, fov_deg"},
    {"camera path key without property", "scene: a.glb\ncamera:\n  target: [0, 0, 0]\n  path: {keys: [{time: 0}]}\n",
     "{time", "camera.path.keys[0]: sets no property; give position, target, up or fov_deg"},
    {"camera path keys not sorted",
     "scene: a.glb\ncamera:\n  target: [0, 0, 0]\n  path:\n    keys:\n      - {time: 1, position: [0, 0, 1]}\n"
     "      - {time: 0.5, position: [0, 0, 2]}\n",
     "0.5", "keys must be sorted by time: 0.5 comes after 1"},
    {"camera path fov", "scene: a.glb\ncamera:\n  target: [0, 0, 0]\n  path: {keys: [{time: 0, position: [0, 0, 1], fov_deg: 180}]}\n",
     "180", "camera.path.keys[0].fov_deg: must be in (0, 179]"},
    {"camera path key at its target",
     "scene: a.glb\ncamera:\n  path: {keys: [{time: 0, position: [0, 0, 1], target: [0, 0, 1]}]}\n", "[0, 0, 1]}",
     "camera.path.keys[0].target: must differ from this key's position"},
    {"camera path zero up", "scene: a.glb\ncamera:\n  target: [0, 0, 0]\n  path: {keys: [{time: 0, position: [0, 0, 1], up: [0, 0, 0]}]}\n",
     "[0, 0, 0]}", "up: must not be the zero vector"},
    // effects: and effects_probe: (docs/config.md#effects).
    {"effects unknown word", "scene: a.glb\neffects: sometimes\n", "sometimes",
     "expected auto, all or a list of effects to run"},
    {"effects unknown name in list", "scene: a.glb\neffects:\n  - indirect\n  - shadows\n", "shadows",
     "unknown effect 'shadows'; the effects a list can name: indirect, volumes"},
    {"effects a map", "scene: a.glb\neffects: {indirect: true}\n", "{indirect", "auto, all or a list of effects"},
    {"effects_probe unknown key", "scene: a.glb\neffects_probe: {size: 32, max_de00: 1}\n", "max_de00", "max_de00"},
    {"effects_probe size too small", "scene: a.glb\neffects_probe:\n  size: 4\n", "4\n", "8"},
    {"effects_probe negative threshold", "scene: a.glb\neffects_probe: {max_p95_de00: -1}\n", "-1", "0"},
    // A name that refers to something the program knows at parse time.
    {"unknown generated scene", "scene: generated:cathedral\n", "generated:cathedral",
     "unknown generated scene 'cathedral'; known: relic_room"},
};

TEST(Config, EveryErrorKindHasItsLineAndColumn) {
    for (const BadCase& c : kBadCases) {
        auto [line, column] = posOf(c.yaml, c.at);
        ASSERT_GT(line, 0) << c.what << ": test needle not in its YAML";
        try {
            parse(c.yaml);
            ADD_FAILURE() << c.what << ": parsed without error";
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().file, "test.yaml") << c.what;
            EXPECT_EQ(e.where().line, line) << c.what << ": " << e.what();
            EXPECT_EQ(e.where().column, column) << c.what << ": " << e.what();
            EXPECT_NE(e.message().find(c.message), std::string::npos)
                << c.what << ": message \"" << e.message() << "\" lacks \"" << c.message << "\"";
        }
    }
}

// Names the config gives to things in the scene (a glTF camera, a glTF light)
// are checked against the loaded scene before anything renders, and the error
// points at the name in the config.
TEST(Config, ReferenceErrorsPointAtTheName) {
    const Scene room = loadScene("generated:relic_room");  // one camera, "Camera"; no lights
    struct RefCase {
        const char* what;
        std::string yaml, at, message;
    };
    const RefCase cases[] = {
        {"no such camera", "scene: generated:relic_room\ncamera:\n  gltf: Showcase\n", "Showcase",
         "the scene has no camera named 'Showcase'; its cameras: 'Camera'"},
        {"no such light", "scene: generated:relic_room\nlights:\n  - {name: key, type: point, position: [0, 2, 0]}\n"
                          "  - gltf: Sun\n    intensity: 3\n",
         "Sun", "the scene has no light named 'Sun'"},
    };
    for (const RefCase& c : cases) {
        const Config config = parse(c.yaml);  // valid on its own
        auto [line, column] = posOf(c.yaml, c.at);
        try {
            validateConfigAgainstScene(room, config);
            ADD_FAILURE() << c.what << ": validated without error";
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().file, "test.yaml") << c.what;
            EXPECT_EQ(e.where().line, line) << c.what << ": " << e.what();
            EXPECT_EQ(e.where().column, column) << c.what << ": " << e.what();
            EXPECT_NE(e.message().find(c.message), std::string::npos) << c.what << ": " << e.message();
        }
    }
    // The camera that exists resolves.
    EXPECT_NO_THROW(validateConfigAgainstScene(room, parse("scene: generated:relic_room\ncamera: {gltf: Camera}\n")));
}

// The position convention spelled out once without the helper: 1-based line and column.
TEST(Config, PositionsAreOneBased) {
    try {
        parse("scene: a.glb\nrender:\n  seed: -1\n");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 3);
        EXPECT_EQ(e.where().column, 9);
        EXPECT_EQ(std::string(e.what()).rfind("test.yaml:3:9: render.seed: ", 0), 0u) << e.what();
    }
}

TEST(Config, EmptyConfigIsInputError) {
    EXPECT_THROW(parse(""), InputError);
    EXPECT_THROW(parse("# only a comment\n"), InputError);
}

TEST(Config, MissingFileNamesIt) {
    auto dir = vpltest::freshTempDir("config");
    std::string path = (dir / "nope.yaml").string();
    try {
        loadConfigFile(path);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, path);
        EXPECT_NE(std::string(e.what()).find("nope.yaml"), std::string::npos);
    }
    EXPECT_THROW(loadConfigFile(dir.string()), InputError);  // a folder
}

// Only a regular file is read, and only up to kMaxConfigBytes: /dev/zero was
// read for 4 GB before failing, a FIFO without a writer would block forever,
// and a 49 MB config peaked at 4 GB in the YAML reader.
TEST(Config, NonRegularAndOversizedFilesAreRefusedBeforeReading) {
    auto dir = vpltest::freshTempDir("config");
    const auto refusal = [](const std::string& path) {
        try {
            loadConfigFile(path);
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().file, path);
            return e.message();
        }
        ADD_FAILURE() << path << ": read without error";
        return std::string();
    };
    if (std::filesystem::exists("/dev/zero")) {
        EXPECT_NE(refusal("/dev/zero").find("is a character device, not a regular file"), std::string::npos);
    }
    const std::string fifo = (dir / "fifo.yaml").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_NE(refusal(fifo).find("is a FIFO, not a regular file"), std::string::npos);

    const std::string big = (dir / "big.yaml").string();
    std::string text = "scene: a.glb\n";
    while (text.size() <= kMaxConfigBytes) text += "# a comment line that pads the file\n";
    std::ofstream(big) << text;
    const std::string message = refusal(big);
    EXPECT_NE(message.find(std::to_string(text.size()) + " bytes"), std::string::npos) << message;
    EXPECT_NE(message.find("at most 1 MiB (1048576 bytes)"), std::string::npos) << message;
    // A file of exactly the limit is read.
    text.resize(kMaxConfigBytes);
    text.back() = '\n';
    std::ofstream(big, std::ios::trunc) << text;
    EXPECT_NO_THROW(loadConfigFile(big));
}

// A folder named as the scene is reported at the config line that names it,
// not as an unreadable glTF file.
TEST(Config, AFolderAsTheSceneIsReportedAtItsLine) {
    auto dir = vpltest::freshTempDir("config");
    std::filesystem::create_directories(dir / "scans");
    const Config c = parse("# scans are in here\nscene: scans\n", dir.string());
    try {
        loadScene(c);
        FAIL() << "loaded a folder";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 2);
        EXPECT_EQ(e.where().column, 8);
        EXPECT_NE(e.message().find("is a folder, not a glTF file"), std::string::npos) << e.message();
    }
}

TEST(Config, LoadFileResolvesAgainstItsFolder) {
    auto dir = vpltest::freshTempDir("config");
    std::filesystem::create_directories(dir / "configs");
    std::string path = (dir / "configs" / "c.yaml").string();
    std::ofstream(path) << "scene: ../scenes/s.glb\noutput:\n  folder: ../out/c\n";
    Config c = loadConfigFile(path);
    EXPECT_EQ(c.sourcePath, path);
    EXPECT_EQ(c.scenePath, (dir / "scenes" / "s.glb").string());
    EXPECT_EQ(c.output.folder, (dir / "out" / "c").string());
}

// The shipped default config parses and says what docs/config.md promises.
TEST(Config, ShippedDefaultConfig) {
    const std::filesystem::path src = vpltest::sourceDir();
    std::string path = (src / "configs" / "default.yaml").string();
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found: set VPLPOOL_SOURCE to the source tree";
    Config c = loadConfigFile(path);
    EXPECT_EQ(c.scenePath, "generated:relic_room");
    EXPECT_EQ(c.width, 256);
    EXPECT_EQ(c.height, 256);
    EXPECT_EQ(c.render.mode, RenderMode::Pooled);
    EXPECT_TRUE(c.output.png);
    EXPECT_FALSE(c.output.exr);
    EXPECT_EQ(std::filesystem::path(c.output.folder), (src / "out" / "default").lexically_normal());
    EXPECT_EQ(c.frames.count(), 36);
    EXPECT_FLOAT_EQ(c.frames.fps, 24.f);
    ASSERT_EQ(c.lights.size(), 1u);
    EXPECT_EQ(c.lights[0].type.value(), LightType::Spot);
    EXPECT_EQ(c.lights[0].path.position.interpolation, Interpolation::CatmullRom);
    EXPECT_GE(c.lights[0].path.position.timesSec.size(), 3u);
    // The sweep covers the whole frame range and goes from left (-x) to right (+x).
    const Track<glm::vec3>& pos = c.lights[0].path.position;
    EXPECT_LE(pos.timesSec.front(), c.frames.timeSec(c.frames.start));
    EXPECT_GE(pos.timesSec.back(), c.frames.timeSec(c.frames.end));
    EXPECT_LT(pos.eval(c.frames.timeSec(c.frames.start)).x, -0.5f);
    EXPECT_GT(pos.eval(c.frames.timeSec(c.frames.end)).x, 0.5f);

    // Against a stand-in for the generated room's bounds (4 x 3 x 4 m, floor at
    // y = 0): every frame resolves, the vase (about y = 1.05 at the centre) is
    // near the image centre, and the light stays inside the room aimed at it.
    Scene room;
    room.bounds.extend(glm::vec3(-2.f, 0.f, -2.f));
    room.bounds.extend(glm::vec3(2.f, 3.f, 2.f));
    EXPECT_NO_THROW(validateConfigAgainstScene(room, c));
    glm::vec3 vase(0.f, 1.05f, 0.f);
    for (int frame = c.frames.start; frame <= c.frames.end; ++frame) {
        FrameSetup f = resolveFrame(room, c, frame);
        glm::vec4 clip = f.camera.clipFromView * f.camera.viewFromWorld * glm::vec4(vase, 1.f);
        EXPECT_LT(std::fabs(clip.x / clip.w), 0.2f);
        EXPECT_LT(std::fabs(clip.y / clip.w), 0.5f);
        ASSERT_EQ(f.lights.size(), 1u);
        const FrameLight& l = f.lights[0];
        EXPECT_TRUE(glm::all(glm::lessThan(l.position, room.bounds.max)) &&
                    glm::all(glm::greaterThan(l.position, room.bounds.min)))
            << "frame " << frame;
        EXPECT_GT(l.position.y, 1.3f);  // above the vase
        EXPECT_NEAR(glm::distance(l.direction, glm::normalize(vase - l.position)), 0.f, 1e-5f);
    }
}

// Every example in the user reference is valid config (fragments get a scene
// line; indented fragments, parts of a bigger map, are skipped).
TEST(Config, DocsExamplesParse) {
    const std::filesystem::path src = vpltest::sourceDir();
    std::ifstream in(src / "docs" / "config.md");
    if (!in) GTEST_SKIP() << "docs/config.md not found under " << src;
    std::string line, block;
    bool inYaml = false;
    int blockLine = 0, lineNo = 0, parsed = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!inYaml && line == "```yaml") {
            inYaml = true;
            block.clear();
            blockLine = lineNo + 1;
        } else if (inYaml && line == "```") {
            inYaml = false;
            if (!block.empty() && block[0] == ' ') continue;
            std::string text = block.find("scene:") == std::string::npos ? "scene: a.glb\n" + block : block;
            EXPECT_NO_THROW(parse(text)) << "docs/config.md example at line " << blockLine << ":\n" << block;
            ++parsed;
        } else if (inYaml) {
            block += line + "\n";
        }
    }
    EXPECT_GE(parsed, 8);
}

}  // namespace
}  // namespace vpl
