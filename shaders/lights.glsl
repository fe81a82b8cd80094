// Shared by mesh.frag, volume.frag and lightvolume.comp: the lamp(s), their shadow maps.
// Light i: type 0 = spot, 1 = directional. A spot is a disc of radius R with radiant intensity
// I(theta) along its axis, I0 cos^n(theta) (profile 0) or a cone falling linearly in the angle
// from the inner to the outer half angle (profile 1); its irradiance at distance d is
// I(theta) / (d^2 + R^2) (render/Light.h). A directional light's radiance is its irradiance.

#define LIGHT_SPOT 0
#define LIGHT_DIRECTIONAL 1
#define LIGHT_PROFILE_LOBE 0
#define LIGHT_PROFILE_CONE 1
#define INV_PI 0.31830988618
#define INV_4PI 0.07957747155

uniform int uLightCount;
uniform int uLightType[MAX_LIGHTS];
uniform vec3 uLightPos[MAX_LIGHTS];        // spot: position (world)
uniform vec3 uLightDir[MAX_LIGHTS];        // spot: beam axis; directional: direction to light
uniform vec3 uLightRadiance[MAX_LIGHTS];   // spot: colour * I0; directional: irradiance
uniform int uLightProfile[MAX_LIGHTS];
uniform float uLightExponent[MAX_LIGHTS];    // lobe: n
uniform float uLightOuterAngle[MAX_LIGHTS];  // cone: half angle (rad)
uniform float uLightInnerAngle[MAX_LIGHTS];  // cone: where the fade starts (rad)
uniform float uLightSourceRadius[MAX_LIGHTS];
uniform int uLightShadowed[MAX_LIGHTS];
uniform mat4 uShadowClipFromWorld[MAX_LIGHTS];
uniform vec3 uShadowOrigin[MAX_LIGHTS];    // directional: a point on the depth-0 plane
uniform float uShadowFar[MAX_LIGHTS];      // depth range stored as depth / far
uniform float uShadowTanHalfFov[MAX_LIGHTS];  // spot: tan(half fov); directional: half width
uniform float uShadowTexel[MAX_LIGHTS];    // 1 / shadow map size
uniform float uShadowNearest[MAX_LIGHTS];  // spot: distance to the nearest caster's bounds (mm)
uniform sampler2D uShadowDepth[MAX_LIGHTS];       // nearest, raw linear depth / far
uniform sampler2DShadow uShadowCompare[MAX_LIGHTS];  // bilinear depth comparison

// Henyey-Greenstein phase function, normalised over the sphere (1 / 4 pi at g = 0); cosTheta
// between the light's direction of travel and the scattered direction.
float phaseHG(float g, float cosTheta) {
    float den = 1.0 + g * g - 2.0 * g * cosTheta;
    return INV_4PI * (1.0 - g * g) / (den * sqrt(den));
}

// Direction from p to light i (unit) and its unshadowed irradiance there.
vec3 lightIncident(int i, vec3 p, out vec3 toLight) {
    if (uLightType[i] == LIGHT_DIRECTIONAL) {
        toLight = uLightDir[i];
        return uLightRadiance[i];
    }
    vec3 d = uLightPos[i] - p;
    float dist2 = dot(d, d);
    toLight = d * inversesqrt(max(dist2, 1e-12));
    float cosAngle = dot(-toLight, uLightDir[i]);
    float profile;
    if (uLightProfile[i] == LIGHT_PROFILE_CONE) {
        float angle = acos(clamp(cosAngle, -1.0, 1.0));
        float width = max(uLightOuterAngle[i] - uLightInnerAngle[i], 1e-6);
        profile = clamp((uLightOuterAngle[i] - angle) / width, 0.0, 1.0);
    } else {
        profile = cosAngle > 0.0 ? pow(cosAngle, uLightExponent[i]) : 0.0;
    }
    float r = uLightSourceRadius[i];
    return uLightRadiance[i] * (profile / max(dist2 + r * r, 1e-8));
}

// The factor the in-scatter volume is stored with (shaders/inscatter.comp): d^2 + R^2 to the
// first light when it is a spot, else 1.
float inScatterWeight(vec3 p) {
    if (uLightCount == 0 || uLightType[0] != LIGHT_SPOT) return 1.0;
    vec3 d = p - uLightPos[0];
    return dot(d, d) + uLightSourceRadius[0] * uLightSourceRadius[0];
}

// Light-space depth of p as stored in the shadow map (mm).
float lightDepth(int i, vec3 p) {
    if (uLightType[i] == LIGHT_DIRECTIONAL) return dot(p - uShadowOrigin[i], -uLightDir[i]);
    return length(p - uLightPos[i]);
}

// Vogel (golden-angle) disc: deterministic, evenly spread taps.
vec2 vogelDisc(int k, int n) {
    float r = sqrt((float(k) + 0.5) / float(n));
    float a = float(k) * 2.39996323;
    return r * vec2(cos(a), sin(a));
}

// Fraction of light i reaching p past the shadow-casting meshes. `soft`: PCSS with the
// penumbra of a disc source of radius R: w = R (dReceiver - dBlocker) / dBlocker (similar
// triangles), measured in shadow-map uv; otherwise a small PCF. n = 0 for points in the gel.
float meshVisibility(int i, vec3 p, vec3 n, bool soft) {
    if (uLightShadowed[i] == 0) return 1.0;
    float dR = lightDepth(i, p);
    float texelWorld = uLightType[i] == LIGHT_SPOT
                           ? 2.0 * dR * uShadowTanHalfFov[i] * uShadowTexel[i]
                           : 2.0 * uShadowTanHalfFov[i] * uShadowTexel[i];
    // Looked up at p itself: an offset across the light's rays (along the normal) would move
    // the shadow's edge on the receiver by the offset times its distance from the lamp's foot
    // over the lamp's height. Against acne instead, a depth bias that grows with the surface's
    // slope to the light (a texel spans texelWorld tan(incidence) in depth).
    vec3 toLight = uLightType[i] == LIGHT_SPOT ? normalize(uLightPos[i] - p) : uLightDir[i];
    float cosIncidence = dot(n, n) > 0.0 ? clamp(abs(dot(n, toLight)), 0.1, 1.0) : 1.0;
    float tanIncidence = sqrt(1.0 - cosIncidence * cosIncidence) / cosIncidence;
    vec3 q = p;
    vec4 c = uShadowClipFromWorld[i] * vec4(q, 1.0);
    if (c.w <= 0.0) return 1.0;
    vec2 uv = c.xy / c.w * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1.0;
    float dQ = dR;
    float bias = texelWorld * (1.0 + 1.5 * tanIncidence) + 1e-3;
    float ref = (dQ - bias) / uShadowFar[i];
    // uv per mm of lateral offset at distance d: k / d (spot), k (directional).
    float k = 0.5 / uShadowTanHalfFov[i];
    float filterUv = 1.5 * uShadowTexel[i];
    if (soft && uLightType[i] == LIGHT_SPOT && uLightSourceRadius[i] > 0.0) {
        float R = uLightSourceRadius[i];
        // Blockers as near the lamp as the nearest caster shadow p through the widest cone.
        float dNear = clamp(uShadowNearest[i], 0.1 * dQ, 0.9 * dQ);
        float searchUv = min(k * R * (dQ - dNear) / (dNear * dQ), 0.1);
        float sum = 0.0;
        int count = 0;
        // A texel counts as a blocker only where it hides part of the disc from p: at depth
        // dB and uv offset o, the rays from p to the disc pass within k R (dQ - dB) / (dB dQ)
        // of p's uv. Blockers outside that cone (a shaft rising toward the lamp, seen within
        // the wide search) would pull the mean depth toward the lamp and widen the penumbra.
        // Where the search's taps are too sparse to land in a narrow cone (a blocker close to
        // p), the blocker nearest p stands in: its cone is the narrowest. 32 taps: with 16, a
        // thin shaft between them was missed often enough to widen a penumbra by a quarter.
        float deepest = 0.0;
        for (int s = 0; s < 32; ++s) {
            vec2 o = vogelDisc(s, 32) * searchUv;
            float z = textureLod(uShadowDepth[i], uv + o, 0.0).r;
            float dT = max(z * uShadowFar[i], 1e-3);
            if (z < ref) {
                deepest = max(deepest, z);
                if (length(o) <= k * R * (dQ - dT) / (dT * dQ)) {
                    sum += z;
                    ++count;
                }
            }
        }
        if (deepest == 0.0) return 1.0;
        float dB = max((count > 0 ? sum / float(count) : deepest) * uShadowFar[i], 1e-3);
        // The wide search's taps are sparse where the cone is narrow: search again, more densely,
        // within the cone at the first estimate's depth (the blockers that matter lie there).
        float coneUv = min(k * R * (dQ - dB) / (dB * dQ), searchUv);
        sum = 0.0;
        count = 0;
        int coneTaps = deepest > 0.0 ? 32 : 0;  // a loop that lit groups of pixels leave at once
        for (int s = 0; s < coneTaps; ++s) {
            vec2 o = vogelDisc(s, 32) * coneUv;
            float z = textureLod(uShadowDepth[i], uv + o, 0.0).r;
            float dT = max(z * uShadowFar[i], 1e-3);
            if (z < ref && length(o) <= k * R * (dQ - dT) / (dT * dQ)) {
                sum += z;
                ++count;
            }
        }
        if (count > 0) dB = max(sum / float(count) * uShadowFar[i], 1e-3);
        filterUv = clamp(k * R * (dQ - dB) / (dB * dQ), uShadowTexel[i], 0.1);
        // 32 taps: the profile across an edge rises in steps of 1/32, so its 10-90 % width is
        // found within a few per cent. llvmpipe runs an if's body for every pixel of a group
        // whatever the condition, but leaves a loop once no pixel's count goes on: the trip
        // count is 0 where no blocker was found, so lit groups skip the filter.
        // Each tap stands for a point of the disc; its ray from p crosses a blocker at depth dT
        // at the offset k R (dQ - dT) / (dT dQ) times the point's place on the disc. The filter
        // places the taps for the mean blocker depth; a tap that lands on a blocker at another
        // depth (a shaft rising toward the lamp) is moved to where its ray crosses that depth
        // and tested there, one step of the fixed point.
        float lit = 0.0;
        int taps = deepest > 0.0 ? 32 : 0;
        float mean = k * R * (dQ - dB) / (dB * dQ);
        for (int s = 0; s < taps; ++s) {
            vec2 disc = vogelDisc(s, 32);
            float z = textureLod(uShadowDepth[i], uv + disc * filterUv, 0.0).r;
            float dT = z < ref ? max(z * uShadowFar[i], 1e-3) : dB;
            float tapUv = clamp(filterUv * (k * R * (dQ - dT) / (dT * dQ)) / mean,
                                uShadowTexel[i], 0.1);
            lit += textureLod(uShadowCompare[i], vec3(uv + disc * tapUv, ref), 0.0);
        }
        return lit / 32.0;
    }
    if (!soft) return textureLod(uShadowCompare[i], vec3(uv, ref), 0.0);
    float lit = 0.0;
    for (int s = 0; s < 8; ++s)
        lit += textureLod(uShadowCompare[i], vec3(uv + vogelDisc(s, 8) * filterUv, ref), 0.0);
    return lit / 8.0;
}
