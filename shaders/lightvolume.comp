#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// Once per frame and lamp: the transmittance from every light-volume voxel to the lamp,
// T = exp(-sum sigma_t * ds) (Beer-Lambert), marched through the density towards the lamp,
// plus the shadow-map visibility of the meshes there (alpha).
layout(local_size_x = 8, local_size_y = 8, local_size_z = 4) in;
layout(rgba32f, binding = 0) uniform writeonly image3D uOut;
uniform float uShadowStep;  // voxels
uniform float uGain;        // vdb_render's -gain: attenuation / (1 + gain * t)

// The transmittance from light voxel `cell` (index-space point pIdx) towards light i, and the
// meshes' shadow there.
void fillAt(int i, ivec3 cell, vec3 pIdx, vec3 dIdx, float tEnd) {
    vec3 pWorld = (uWorldFromIndex * vec4(pIdx, 1.0)).xyz;
    // mm of path per voxel of index-space path along dIdx
    float mmPerVoxel = length(mat3(uWorldFromIndex) * dIdx);
    // Per voxel per unit density; with the similarity relation, the share of the scattering
    // that stays in the beam does not attenuate it (volume_common.glsl).
    vec3 sigmaT = (uAbsorption + uScattering * (1.0 - uForwardShare)) * mmPerVoxel;
    // Steps on multiples of the shadow step, counted up front: llvmpipe runs a branch's both
    // sides for a group of invocations but leaves a loop once none of them goes on, so a
    // fixed trip count with no test inside is the cheapest march (a density under the cutoff
    // adds nothing by its mask).
    vec3 tau = vec3(0.0);
    // The uniforms the loop reads (densityAt's far corner included), as values of this invocation:
    // llvmpipe loads a uniform per lane where it is used, in the loop too, but keeps a
    // computed value in a register. The step is positive, the gain and the grid's far corner
    // at least 0, densities too (a cutoff under 0 cuts nothing), so the max with a negative
    // number changes nothing.
    float below = -1.0 - abs(tEnd);
    float stepV = max(uShadowStep, below), cutoff = max(uCutoff, below), gain = max(uGain, below);
    vec3 hi = max(uDims - 0.5, vec3(below));
    int steps = int(ceil(max(tEnd, 0.0) / stepV));
    for (int s = 0; s < steps; ++s) {
        float t = float(s) * stepV;
        float h = min(stepV, tEnd - t);
        float d = densityClampedTo(pIdx + dIdx * (t + 0.5 * h), hi);
        tau += sigmaT * ((d >= cutoff ? d : 0.0) * h / (1.0 + gain * t));
    }
    float vis = meshVisibility(i, pWorld, vec3(0.0), false);
    imageStore(uOut, cell, vec4(exp(-tau), vis));
}

void fill(int i) {
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    ivec3 size = imageSize(uOut);
    if (any(greaterThanEqual(cell, size))) return;
    vec3 pIdx = (vec3(cell) + 0.5) * (uDims / vec3(size)) - 0.5;
    vec3 dIdx;
    float tLight = 1e30;
    if (uLightType[i] == LIGHT_DIRECTIONAL) {
        dIdx = normalize(mat3(uIndexFromWorld) * uLightDir[i]);
    } else {
        vec3 lIdx = (uIndexFromWorld * vec4(uLightPos[i], 1.0)).xyz;
        dIdx = lIdx - pIdx;
        tLight = length(dIdx);
        dIdx = tLight > 0.0 ? dIdx / tLight : vec3(0.0, 0.0, 1.0);
    }
    vec3 invD = 1.0 / dIdx;
    float tEnd = min(exitT(pIdx, invD, vec3(-0.5), uDims - 0.5), tLight);
    // Only part of the gel changed: a voxel whose ray towards the lamp misses it keeps its
    // value. A loop of 0 or 1 trips: llvmpipe runs an if's body for a whole group of
    // invocations, but skips a loop that none of them enters.
    bool remake = uPartial == 0 || rayToLightMeetsChange(i, pIdx);
    for (int once = remake ? 1 : 0; once > 0; --once) fillAt(i, cell, pIdx, dIdx, tEnd);
}

void main() {
    // One program per light slot (LIGHT_SLOT), so that every sampler-array lookup
    // (uLightVolume[i], uShadowDepth[i]) names one fixed texture unit, and no invocation runs
    // the other slots' code under a mask, as llvmpipe would for a branch on the slot.
    fill(LIGHT_SLOT);
}
