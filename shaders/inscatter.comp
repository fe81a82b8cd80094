#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// Once per frame, after the light volumes: at every light-volume voxel, the light the lamps
// scatter towards the camera, S = sum_i E_i T_i V_i p(cos theta_i) (E: irradiance, T: gel
// transmittance, V: mesh shadow, p: the normalised Henyey-Greenstein phase towards the eye),
// and the light they reflect off gel surfaces (normalised Blinn-Phong on the density gradient,
// the cue that shows the nearly clear vitreous). The gel march then reads a texture instead
// of evaluating every lamp; with one lamp, one fetch gives both (the highlight's size in the
// in-scatter's alpha). S is stored times w = d^2 + R^2 of the first spot
// lamp (inScatterWeight), which takes out the one factor that varies faster than a light voxel
// near the fibre: the march divides it out per sample, so the light stays smooth at the tip.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 4) in;
layout(rgba32f, binding = 0) uniform writeonly image3D uOut;
layout(rgba32f, binding = 1) uniform writeonly image3D uOutHighlight;
uniform vec3 uEye;
uniform float uSpecular;
uniform float uShininess;
uniform float uGradientFull;  // density change per voxel of a full surface

// Light i scattered towards the eye (ray direction dir: cos theta between the light's travel,
// -l, and the scattered direction, -dir), and (highlight) reflected off a gel surface of
// normal n.
vec3 scatteredFrom(int i, ivec3 cell, vec3 pWorld, vec3 dir, vec3 n, inout vec3 highlight) {
    vec3 l;
    vec3 e = lightIncident(i, pWorld, l);
    if (max(e.r, max(e.g, e.b)) <= 0.0) return vec3(0.0);
    vec4 lv = texelFetch(uLightVolume[i], cell, 0);
    vec3 lit = e * lv.rgb * lv.a;
    // The lobe normalised as the meshes' (mesh.frag), on a surface of normal n.
    highlight += lit * ((uShininess + 8.0) * (0.125 * INV_PI) *
                        pow(max(dot(n, normalize(l - dir)), 0.0), uShininess) *
                        max(dot(n, l), 0.0));
    return lit * (uPhaseScale * phaseHG(uAnisotropy, dot(l, dir)));
}

// The in-scatter and highlight at light voxel `cell` (index-space point pIdx, light voxels of
// `step` grid voxels).
void scatterAt(ivec3 cell, vec3 pIdx, vec3 step) {
    vec3 pWorld = (uWorldFromIndex * vec4(pIdx, 1.0)).xyz;
    vec3 dir = normalize(pWorld - uEye);
    // Density gradient over one light voxel (central differences, index space).
    vec3 g = vec3(densityAt(pIdx + vec3(step.x, 0, 0)) - densityAt(pIdx - vec3(step.x, 0, 0)),
                  densityAt(pIdx + vec3(0, step.y, 0)) - densityAt(pIdx - vec3(0, step.y, 0)),
                  densityAt(pIdx + vec3(0, 0, step.z)) - densityAt(pIdx - vec3(0, 0, step.z))) /
             (2.0 * step);
    float surface = clamp(length(g) / uGradientFull, 0.0, 1.0);
    vec3 n = transpose(mat3(uIndexFromWorld)) * g;  // gradients map with the inverse transpose
    n = length(n) > 0.0 ? normalize(n) : -dir;
    if (dot(n, -dir) < 0.0) n = -n;
    vec3 sum = vec3(0.0), highlight = vec3(0.0);
    // LIGHT_COUNT: one program per number of lights (llvmpipe would run a branch on the
    // count for every invocation).
#if LIGHT_COUNT > 0
    sum += scatteredFrom(0, cell, pWorld, dir, n, highlight);
#endif
#if LIGHT_COUNT > 1
    sum += scatteredFrom(1, cell, pWorld, dir, n, highlight);
#endif
#if LIGHT_COUNT > 2
    sum += scatteredFrom(2, cell, pWorld, dir, n, highlight);
#endif
    vec3 inScatter = min(sum * inScatterWeight(pWorld), vec3(65000.0));
    highlight = min(uSpecular * surface * highlight, vec3(65000.0));
#if LIGHT_COUNT == 1
    // One lamp: the highlight has the in-scatter's colour (both are the light reaching the
    // voxel times a number), so its sum over the channels, in alpha, gives it whole, and the
    // gel march takes both in one fetch (volume.frag, GEL_HIGHLIGHTS 2).
    imageStore(uOut, cell, vec4(inScatter, highlight.r + highlight.g + highlight.b));
#else
    imageStore(uOut, cell, vec4(inScatter, 1.0));
    imageStore(uOutHighlight, cell, vec4(highlight, 1.0));
#endif
}

void main() {
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    ivec3 size = imageSize(uOut);
    if (any(greaterThanEqual(cell, size))) return;
    vec3 pIdx = (vec3(cell) + 0.5) * (uDims / vec3(size)) - 0.5;
    vec3 step = uDims / vec3(size);
    // Only part of the gel changed, the eye where it was: a voxel whose light volumes kept
    // their values and whose gradient's stencil misses the change keeps its own. A loop of
    // 0 or 1 trips: llvmpipe runs an if's body for a whole group of invocations, but skips a
    // loop that none of them enters.
    bool remake = uPartial == 0 || (all(greaterThanEqual(pIdx + step, uChangedLo)) &&
                                    all(lessThanEqual(pIdx - step, uChangedHi)));
#if LIGHT_COUNT > 0
    remake = remake || rayToLightMeetsChange(0, pIdx);
#endif
#if LIGHT_COUNT > 1
    remake = remake || rayToLightMeetsChange(1, pIdx);
#endif
#if LIGHT_COUNT > 2
    remake = remake || rayToLightMeetsChange(2, pIdx);
#endif
    for (int once = remake ? 1 : 0; once > 0; --once) scatterAt(cell, pIdx, step);
}
