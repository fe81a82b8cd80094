#version 450 core
// Linear RGBA -> sRGB-encoded RGBA8 (alpha stays linear).
uniform sampler2D uLinear;
layout(location = 0) out vec4 outColor;

vec3 srgbFromLinear(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec4 c = texelFetch(uLinear, ivec2(gl_FragCoord.xy), 0);
    outColor = vec4(srgbFromLinear(c.rgb), clamp(c.a, 0.0, 1.0));
}
