#include "pipeline/scene.h"

namespace vpl {

std::size_t Scene::triangleCount() const {
    std::size_t n = 0;
    for (const auto& p : primitives) n += p.indices.size() / 3;
    return n;
}

}  // namespace vpl
