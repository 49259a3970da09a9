#pragma once
// What the mesh-math tests share (tests/pipeline/geometry_test.cpp,
// tests/pipeline/mikktspace_test.cpp): vector expectations and a unit quad.
#include "pipeline/geometry.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace meshtest {

constexpr float kEps = 1e-5f;

inline void expectVec(const glm::vec3& a, const glm::vec3& b, float eps = kEps) {
    EXPECT_NEAR(a.x, b.x, eps) << "x";
    EXPECT_NEAR(a.y, b.y, eps) << "y";
    EXPECT_NEAR(a.z, b.z, eps) << "z";
}

inline void expectUnitFinite(const glm::vec3& v) {
    ASSERT_TRUE(vpl::isFinite(v)) << v.x << " " << v.y << " " << v.z;
    EXPECT_NEAR(glm::length(v), 1.f, 1e-5f);
}

// Unit square in the XY plane, counter-clockwise seen from +Z.
inline const std::vector<glm::vec3> kQuad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
inline const std::vector<std::uint32_t> kQuadIndices = {0, 1, 2, 0, 2, 3};

}  // namespace meshtest
