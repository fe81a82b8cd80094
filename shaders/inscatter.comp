#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// Once per frame, after the light volumes: the light the lamps scatter towards the camera at
// every light-volume voxel, sum_i E_i T_i V_i p(cos theta_i) (E: irradiance with the cone
// and 1/d^2, T: gel transmittance, V: mesh shadow, p: phase towards the eye). The gel march
// then reads one texture per sample instead of evaluating every lamp.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
layout(rgba32f, binding = 0) uniform writeonly image3D uOut;
layout(rgba32f, binding = 1) uniform writeonly image3D uOutHighlight;
uniform vec3 uEye;
uniform float uAnisotropy;
uniform float uSpecular;
uniform float uShininess;
uniform float uGradientFull;  // density change per voxel of a full surface

// Henyey-Greenstein, scaled so that g = 0 gives 1 (vdb_render's convention).
float phase(float cosTheta) {
    float g = uAnisotropy;
    if (g == 0.0) return 1.0;
    float den = 1.0 + g * g - 2.0 * g * cosTheta;
    return (1.0 - g * g) / (den * sqrt(den));
}

// Light i scattered towards the eye, and (highlight) reflected off a gel surface of normal n
// (Blinn-Phong on the density gradient, the cue that shows the nearly clear vitreous).
vec3 scatteredFrom(int i, ivec3 cell, vec3 pWorld, vec3 dir, vec3 n, inout vec3 highlight) {
    vec3 l;
    vec3 e = lightIncident(i, pWorld, l);
    if (max(e.r, max(e.g, e.b)) <= 0.0) return vec3(0.0);
    vec4 lv = texelFetch(uLightVolume[i], cell, 0);
    vec3 lit = e * lv.rgb * lv.a;
    highlight += lit * pow(max(dot(n, normalize(l - dir)), 0.0), uShininess);
    return lit * phase(dot(l, -dir));
}

void main() {
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    ivec3 size = imageSize(uOut);
    if (any(greaterThanEqual(cell, size))) return;
    vec3 pIdx = (vec3(cell) + 0.5) * (uDims / vec3(size)) - 0.5;
    vec3 pWorld = (uWorldFromIndex * vec4(pIdx, 1.0)).xyz;
    vec3 dir = normalize(pWorld - uEye);
    // Density gradient over one light voxel (central differences, index space).
    vec3 step = uDims / vec3(size);
    vec3 g = vec3(densityAt(pIdx + vec3(step.x, 0, 0)) - densityAt(pIdx - vec3(step.x, 0, 0)),
                  densityAt(pIdx + vec3(0, step.y, 0)) - densityAt(pIdx - vec3(0, step.y, 0)),
                  densityAt(pIdx + vec3(0, 0, step.z)) - densityAt(pIdx - vec3(0, 0, step.z))) /
             (2.0 * step);
    float surface = clamp(length(g) / uGradientFull, 0.0, 1.0);
    vec3 n = transpose(mat3(uIndexFromWorld)) * g;  // gradients map with the inverse transpose
    n = length(n) > 0.0 ? normalize(n) : -dir;
    if (dot(n, -dir) < 0.0) n = -n;
    vec3 sum = vec3(0.0), highlight = vec3(0.0);
    if (uLightCount > 0) sum += scatteredFrom(0, cell, pWorld, dir, n, highlight);
    if (uLightCount > 1) sum += scatteredFrom(1, cell, pWorld, dir, n, highlight);
    if (uLightCount > 2) sum += scatteredFrom(2, cell, pWorld, dir, n, highlight);
    imageStore(uOut, cell, vec4(min(sum, vec3(65000.0)), 1.0));
    imageStore(uOutHighlight, cell, vec4(min(uSpecular * surface * highlight, vec3(65000.0)), 1.0));
}
