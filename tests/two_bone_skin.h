#pragma once
// A two-bone rig for the skinning tests: node 0 carries the mesh and skin 0,
// joint 0 is node 1 (at the origin), joint 1 its child node 2 at x = 1, and an
// animation turns joint 1 by `turnDeg` about +z over the first second. A
// primitive on it bends about x = 1 (tests/pipeline/motion_test.cpp,
// tests/reference/moving_meshes_test.cpp).
#include "pipeline/scene.h"

#include <glm/gtc/matrix_transform.hpp>

namespace vpltest {

inline void addTwoBoneRig(vpl::Scene& s, float turnDeg) {
    s.nodes.resize(3);
    s.nodes[0].mesh = 0;
    s.nodes[0].skin = 0;
    s.nodes[1].children = {2};
    s.nodes[2].parent = 1;
    s.nodes[2].translation = {1, 0, 0};
    s.rootNodes = {0, 1};
    vpl::Skin skin;
    skin.joints = {1, 2};
    skin.inverseBind = {glm::mat4(1.f), glm::translate(glm::mat4(1.f), glm::vec3(-1, 0, 0))};
    s.skins.push_back(skin);
    vpl::Animation a;
    vpl::AnimationSampler turn;
    turn.timesSec = {0.f, 1.f};
    const glm::quat q = glm::angleAxis(glm::radians(turnDeg), glm::vec3(0, 0, 1));
    turn.values = {glm::vec4(0, 0, 0, 1), glm::vec4(q.x, q.y, q.z, q.w)};
    a.samplers.push_back(turn);
    a.channels.push_back(vpl::AnimationChannel{0, 2, vpl::AnimationPath::Rotation});
    a.durationSec = 1.f;
    s.animations.push_back(a);
}

}  // namespace vpltest
