// vpl_shadow.frag.glsl for alpha-masked casters.
#define ALPHA_MASKED
#include "vpl_shadow.frag.glsl"
