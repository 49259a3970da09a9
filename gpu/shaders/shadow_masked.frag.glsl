// shadow.frag.glsl for alpha-masked casters.
#define ALPHA_MASKED
#include "shadow.frag.glsl"
