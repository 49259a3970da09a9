#include "pipeline/animation_choice.h"

#include <cstdlib>

namespace vpl {

namespace {

// spec as a non-negative decimal index, or -1.
long indexOf(const std::string& spec) {
    if (spec.empty() || spec.size() > 9) return -1;
    for (char c : spec)
        if (c < '0' || c > '9') return -1;
    return std::strtol(spec.c_str(), nullptr, 10);
}

}  // namespace

void chooseAnimation(Scene& scene, const AnimationChoice& choice) {
    if (choice.spec == "all") return;
    const std::size_t count = scene.animations.size();
    std::size_t chosen = count;
    if (const long index = indexOf(choice.spec); index >= 0) {
        if (std::size_t(index) >= count)
            throw InputError(choice.where, "animation " + choice.spec + ": the scene has " + std::to_string(count) +
                                               " animation(s)" + (count ? ", 0.." + std::to_string(count - 1) : ""));
        chosen = std::size_t(index);
    } else {
        std::string names;
        for (std::size_t i = 0; i < count; ++i) {
            names += (names.empty() ? "" : ", ") + std::to_string(i) + " '" + scene.animations[i].name + "'";
            if (scene.animations[i].name != choice.spec) continue;
            if (chosen < count)
                throw InputError(choice.where, "animation '" + choice.spec + "': animations " + std::to_string(chosen) +
                                                   " and " + std::to_string(i) + " share the name; choose by index");
            chosen = i;
        }
        if (chosen == count)
            throw InputError(choice.where, "no animation named '" + choice.spec + "'; the scene has " +
                                               (count ? names : std::string("none")) + " (or all)");
    }
    Animation kept = std::move(scene.animations[chosen]);
    scene.animations.clear();
    scene.animations.push_back(std::move(kept));
}

}  // namespace vpl
