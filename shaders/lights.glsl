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
uniform sampler2D uShadowDepth[MAX_LIGHTS];       // nearest, raw linear depth / far
uniform sampler2DShadow uShadowCompare[MAX_LIGHTS];  // bilinear depth comparison
// A spot's disc: uAreaSamples[i] points of it (radius uLightSourceRadius[i] times uAreaDisc,
// in the light's x and y), a shadow map from each (render/impl/ShadowPass.h), 0 for none.
uniform mat4 uShadowLightFromWorld[MAX_LIGHTS];
uniform int uAreaSamples[MAX_LIGHTS];
uniform float uAreaTexel[MAX_LIGHTS];  // 1 / their size
uniform vec2 uAreaDisc[MAX_AREA_SAMPLES];
uniform sampler2DArrayShadow uAreaShadow[MAX_LIGHTS];  // bilinear depth comparison, per layer
uniform sampler2D uAreaTiles[MAX_LIGHTS];  // nearest caster within reach (shadowtiles.comp)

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

// Fraction of light i reaching p past the shadow-casting meshes. `soft`: a spot's disc by its
// points' shadow maps, else a small PCF; otherwise the centre's hard shadow (bilinear). n = 0
// for points in the gel.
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
    if (soft && uAreaSamples[i] > 0) {
        // The disc's visibility from p: the mean over its points of each one's hard shadow,
        // looked up in that point's map (the centre's view shifted by the point's offset o in
        // the light's x and y: uv from (x - o) / -z, depth |(x - o, z)|), with the bias above
        // for those maps' texels.
        // Stratified over the disc, the mean converges to the area light's visibility (Heckbert
        // and Herf 1997, scenes/README.md's references), so the penumbra's width and profile
        // follow the geometry (umbra, penumbra, a blocker that rises towards the lamp) with no
        // estimate of the blocker's depth.
        // No caster within reach of p's tile: the whole disc is seen, and the loop (a trip
        // count of 0 for a group of pixels, which llvmpipe then skips) takes no lookups.
        ivec2 tiles = textureSize(uAreaTiles[i], 0);
        ivec2 tile = ivec2(uv / (uShadowTexel[i] * float(TILE)));  // TILE texels of the map
        float nearest = texelFetch(uAreaTiles[i], min(tile, tiles - 1), 0).r;
        vec3 lv = (uShadowLightFromWorld[i] * vec4(p, 1.0)).xyz;
        float R = uLightSourceRadius[i];
        float areaBias =
            2.0 * dR * uShadowTanHalfFov[i] * uAreaTexel[i] * (1.0 + 1.5 * tanIncidence) + 1e-3;
        float lit = 0.0;
        int points = nearest < ref ? uAreaSamples[i] : 0;
        for (int s = 0; s < points; ++s) {
            vec2 xy = lv.xy - R * uAreaDisc[s];
            vec2 uvS = 0.5 + k * xy / -lv.z;
            float refS = (sqrt(dot(xy, xy) + lv.z * lv.z) - areaBias) / uShadowFar[i];
            // Zero gradients: level 0, with no implicit derivatives in the loop.
            lit += textureGrad(uAreaShadow[i], vec4(uvS, float(s), refS), vec2(0.0), vec2(0.0));
        }
        return points > 0 ? lit / float(points) : 1.0;
    }
    if (!soft) return textureLod(uShadowCompare[i], vec3(uv, ref), 0.0);
    float lit = 0.0;
    for (int s = 0; s < 8; ++s)
        lit += textureLod(uShadowCompare[i], vec3(uv + vogelDisc(s, 8) * filterUv, ref), 0.0);
    return lit / 8.0;
}
