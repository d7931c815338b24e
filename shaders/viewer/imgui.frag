// Dear ImGui fragments: texture (font atlas or a user texture) times the vertex colour.
uniform sampler2D tex;
in vec2 v_uv;
in vec4 v_color;
out vec4 frag_color;

void main() {
    frag_color = v_color * texture(tex, v_uv);
}
