#pragma once
// Which of a glTF file's animations a render plays (the config's `animation:`,
// `--animation`). By default every animation plays, together: exporters often
// split one motion over several animations (one per node, or the wheels apart
// from the body), and a file with one animation plays it either way. Blender
// imports each animation as an action and plays one; three.js plays none until
// asked; playing all is the choice that shows everything the file moves,
// and one animation is a name or an index away.
#include "pipeline/error.h"
#include "pipeline/scene.h"

#include <string>

namespace vpl {

struct AnimationChoice {
    std::string spec = "all";  // "all", an animation's index (0-based) or its name
    SourceLoc where{"(default config)", 0, 0, "animation"};
};

// Keeps only the chosen animation in `scene` (all of them for "all"): a
// non-negative integer is an index, anything else a name (an animation whose
// name is a number or "all" is chosen by its index). Throws InputError at
// choice.where for an index past the file's animations, an unknown name (the
// message lists the file's names) or a name two animations share.
void chooseAnimation(Scene& scene, const AnimationChoice& choice);

}  // namespace vpl
