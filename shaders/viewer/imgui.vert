// Dear ImGui vertices (pixelview/viewer/imgui_renderer.py): position in display pixels, uv, colour.
uniform mat4 projection;
in vec2 in_pos;
in vec2 in_uv;
in vec4 in_color;
out vec2 v_uv;
out vec4 v_color;

void main() {
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = projection * vec4(in_pos, 0.0, 1.0);
}
