#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// Once per frame, after the light volumes, where the gel has highlights: the lamps' light
// reflected towards the eye off gel surfaces at every light-volume voxel (normalised
// Blinn-Phong on the density gradient, the cue that shows the nearly clear vitreous),
// sum_i E_i T_i V_i ks (n + 8) / (8 pi) (n.h_i)^n (n.l_i) (E: irradiance, T: gel transmittance, V: mesh shadow). Highlights vary slowly
// with the lamp's direction, so a light voxel's worth of them is read per sample; the gel's
// scattering itself is evaluated per sample (volume.frag).
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
layout(rgba32f, binding = 0) uniform writeonly image3D uOutHighlight;
uniform vec3 uEye;
uniform float uSpecular;
uniform float uShininess;
uniform float uGradientFull;  // density change per voxel of a full surface

vec3 reflectedFrom(int i, ivec3 cell, vec3 pWorld, vec3 dir, vec3 n) {
    vec3 l;
    vec3 e = lightIncident(i, pWorld, l);
    if (max(e.r, max(e.g, e.b)) <= 0.0) return vec3(0.0);
    vec4 lv = texelFetch(uLightVolume[i], cell, 0);
    // The lobe normalised as the meshes' (mesh.frag), on a surface of normal n.
    float lobe = (uShininess + 8.0) * (0.125 * INV_PI) *
                 pow(max(dot(n, normalize(l - dir)), 0.0), uShininess) * max(dot(n, l), 0.0);
    return e * lv.rgb * (lv.a * lobe);
}

void main() {
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    ivec3 size = imageSize(uOutHighlight);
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
    vec3 highlight = vec3(0.0);
    if (uLightCount > 0) highlight += reflectedFrom(0, cell, pWorld, dir, n);
    if (uLightCount > 1) highlight += reflectedFrom(1, cell, pWorld, dir, n);
    if (uLightCount > 2) highlight += reflectedFrom(2, cell, pWorld, dir, n);
    imageStore(uOutHighlight, cell, vec4(min(uSpecular * surface * highlight, vec3(65000.0)), 1.0));
}
