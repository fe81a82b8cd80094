#version 450 core
// Shadow map: depth of the shadow-casting meshes from light uLight.
layout(location = 0) in vec3 aPosition;
uniform mat4 uWorldFromObject;
uniform mat4 uClipFromWorld;
out vec3 vWorld;
void main() {
    vec4 w = uWorldFromObject * vec4(aPosition, 1.0);
    vWorld = w.xyz;
    gl_Position = uClipFromWorld * w;
}
