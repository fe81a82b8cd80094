// The gel's density texture, its occupancy grid and the lamps' light volumes.
// Index space: voxel centres at integer (i, j, k), the texture spanning [-0.5, dims - 0.5].

uniform int uHasVolume;
// The density as records of four (render/impl/DensityRecords.h): record floor(p) + 1 and the
// one above it in z hold the eight densities a trilinear lookup at p takes.
layout(rgba32f, binding = DENSITY_RECORDS_UNIT) readonly uniform image3D uDensityRecords;
uniform sampler3D uOccupancy;  // R32F: max density of a block plus an apron (GpuVolume.h)
uniform vec3 uDims;
uniform float uOccBlock;  // block edge in voxels
uniform mat4 uIndexFromWorld;
uniform mat4 uWorldFromIndex;
uniform vec3 uAbsorption;  // per mm per unit density
uniform vec3 uScattering;
uniform float uCutoff;
uniform float uAnisotropy;  // Henyey-Greenstein g
uniform float uPhaseScale;
// Multiple scattering by the similarity relation (render/TransferFunction.h): the share g of
// the scattered light that goes on forward counts as unscattered, so rays are attenuated by
// sigma_a + (1 - g) sigma_s; 0 for single scattering alone.
uniform float uForwardShare;  // 1, or 4 pi for vdb_render's unnormalised phase function
uniform sampler3D uLightVolume[MAX_LIGHTS];  // rgb: gel transmittance, a: mesh visibility

vec3 texFromIndex(vec3 pIdx) {
    return (pIdx + 0.5) / uDims;
}

// The density at pIdx, trilinear with GL's clamp to edge, for pIdx in [-1, dims] (the records'
// padding replicates the grid's faces). Two image loads: llvmpipe inlines them, where it
// would call a function for each texture lookup (Mesa's gallivm/lp_bld_sample_soa.c).
float densityInGrid(vec3 pIdx) {
    vec3 u = pIdx + 1.0;
    vec3 i0 = floor(u);
    vec3 f = u - i0;
    ivec3 i = ivec3(i0);
    vec4 below = imageLoad(uDensityRecords, i);
    vec4 above = imageLoad(uDensityRecords, ivec3(i.xy, i.z + 1));
    vec4 atZ = mix(below, above, f.z);         // (x0 y0, x1 y0, x0 y1, x1 y1)
    vec2 atX = mix(atZ.xz, atZ.yw, f.x);       // (y0, y1)
    return mix(atX.x, atX.y, f.y);
}

// The same anywhere: beyond the grid, its faces' density; hi is the grid's far corner,
// uDims - 0.5 (a loop passes it as its own value, lightvolume.comp).
float densityClampedTo(vec3 pIdx, vec3 hi) {
    return densityInGrid(clamp(pIdx, vec3(-0.5), hi));
}

float densityAt(vec3 pIdx) {
    return densityClampedTo(pIdx, uDims - 0.5);
}

uniform ivec3 uOccDims;

// The occupancy grid's uniforms as values of the caller (a loop that reads a uniform in
// llvmpipe loads it per lane on every trip; a computed value stays in a register).
struct Occupancy {
    float block;     // uOccBlock
    ivec3 last;      // uOccDims - 1
    float cutoff;    // uCutoff
};

bool blockOccupied(Occupancy occ, vec3 pIdx) {
    ivec3 b = clamp(ivec3(floor((pIdx + 0.5) / occ.block)), ivec3(0), occ.last);
    return texelFetch(uOccupancy, b, 0).r >= occ.cutoff;
}

// Ray parameter where the ray o + t d (index space) leaves the box [lo, hi].
float exitT(vec3 o, vec3 invD, vec3 lo, vec3 hi) {
    vec3 t0 = (lo - o) * invD, t1 = (hi - o) * invD;
    vec3 tMax = max(t0, t1);
    return min(tMax.x, min(tMax.y, tMax.z));
}

// Ray parameter where the ray o + t d (index space) enters the box [lo, hi].
float entryT(vec3 o, vec3 invD, vec3 lo, vec3 hi) {
    vec3 t0 = (lo - o) * invD, t1 = (hi - o) * invD;
    vec3 tMin = min(t0, t1);
    return max(tMin.x, max(tMin.y, tMin.z));
}

// Entry and exit of the volume box; returns false when missed.
bool boxInterval(vec3 o, vec3 d, out float tNear, out float tFar) {
    vec3 invD = 1.0 / d;
    vec3 t0 = (vec3(-0.5) - o) * invD, t1 = (uDims - 0.5 - o) * invD;
    vec3 tMin = min(t0, t1), tMax = max(t0, t1);
    tNear = max(tMin.x, max(tMin.y, tMin.z));
    tFar = min(tMax.x, min(tMax.y, tMax.z));
    return tFar > max(tNear, 0.0);
}

// The index-space box [lo, hi] of the occupancy block containing pIdx.
void occupancyBlockAt(Occupancy occ, vec3 pIdx, out vec3 lo, out vec3 hi) {
    lo = floor((pIdx + 0.5) / occ.block) * occ.block - 0.5;
    hi = lo + occ.block;
}

// Where the ray leaves the occupancy block containing pIdx (index-space parameter).
float skipEmptyBlock(Occupancy occ, vec3 o, vec3 invD, vec3 pIdx) {
    vec3 lo, hi;
    occupancyBlockAt(occ, pIdx, lo, hi);
    return exitT(o, invD, lo, hi);
}

// Where the ray enters the occupancy block containing pIdx (index-space parameter).
float enterBlock(Occupancy occ, vec3 o, vec3 invD, vec3 pIdx) {
    vec3 lo, hi;
    occupancyBlockAt(occ, pIdx, lo, hi);
    return entryT(o, invD, lo, hi);
}

// Only part of the gel changed since the light volumes were made (render/impl/LightVolumePass.h):
// the voxels in [uChangedLo, uChangedHi] (index space, with the one voxel that trilinear
// reads reach); the light volumes' voxels whose rays towards the lamps miss it keep their
// values.
uniform int uPartial;
uniform vec3 uChangedLo;
uniform vec3 uChangedHi;

// Whether the segment p + t d, t in [0, tEnd], meets the box [lo, hi] (slabs; a zero
// direction component made tiny, so that no 0 * inf appears).
bool segmentMeetsBox(vec3 p, vec3 d, float tEnd, vec3 lo, vec3 hi) {
    vec3 invD = 1.0 / mix(d, vec3(1e-20), lessThan(abs(d), vec3(1e-20)));
    vec3 t0 = (lo - p) * invD, t1 = (hi - p) * invD;
    vec3 tMin = min(t0, t1), tMax = max(t0, t1);
    return max(max(tMin.x, tMin.y), max(tMin.z, 0.0)) <=
           min(min(tMax.x, tMax.y), min(tMax.z, tEnd));
}

// Whether the ray from pIdx towards light i (to the lamp, or on for a directional light) meets
// the changed voxels: the one test lightvolume.comp and inscatter.comp both make, so that the
// in-scatter is made again wherever its light voxels were.
bool rayToLightMeetsChange(int i, vec3 pIdx) {
    vec3 dIdx;
    float tEnd;
    if (uLightType[i] == LIGHT_DIRECTIONAL) {
        dIdx = mat3(uIndexFromWorld) * uLightDir[i];
        tEnd = 1e30;
    } else {
        dIdx = (uIndexFromWorld * vec4(uLightPos[i], 1.0)).xyz - pIdx;
        tEnd = 1.0;
    }
    return segmentMeetsBox(pIdx, dIdx, tEnd, uChangedLo, uChangedHi);
}
