// shadow.vert.glsl for alpha-masked casters.
#define ALPHA_MASKED
#include "shadow.vert.glsl"
