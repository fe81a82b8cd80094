#version 450 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
uniform mat4 uWorldFromObject;
uniform mat3 uNormalWorldFromObject;
uniform mat4 uClipFromWorld;
out vec3 vWorld;
out vec3 vNormal;
out vec3 vObject;
out vec2 vUv;
void main() {
    vec4 w = uWorldFromObject * vec4(aPosition, 1.0);
    vWorld = w.xyz;
    vObject = aPosition;
    vNormal = uNormalWorldFromObject * aNormal;
    vUv = aUv;
    gl_Position = uClipFromWorld * w;
}
