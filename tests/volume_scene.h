#pragma once
// Scenes of the volume tests (reference and GPU), built from primitives directly.
#include "pipeline/scene.h"

#include <glm/glm.hpp>

namespace vpltest {

// A one-sided quad with corners corner, corner+u, corner+u+v, corner+v, its
// normal along cross(u, v), material 0.
inline vpl::Primitive quad(const glm::vec3& corner, const glm::vec3& u, const glm::vec3& v) {
    vpl::Primitive p;
    p.name = "quad";
    p.positions = {corner, corner + u, corner + u + v, corner + v};
    p.normals.assign(4, glm::normalize(glm::cross(u, v)));
    p.indices = {0, 1, 2, 0, 2, 3};
    p.material = 0;
    for (auto& q : p.positions) p.bounds.extend(q);
    return p;
}

}  // namespace vpltest
