#version 450 core
// Stores linear light-space depth / far: the distance from the lamp (or a point of its disc).
in vec3 vWorld;
uniform int uType;  // 0 spot, 1 directional
uniform vec3 uLightPos;
uniform vec3 uDirToLight;
uniform vec3 uOrigin;
uniform float uFar;
void main() {
    float d = uType == 0 ? length(vWorld - uLightPos) : dot(vWorld - uOrigin, -uDirToLight);
    gl_FragDepth = clamp(d / uFar, 0.0, 1.0);
}
