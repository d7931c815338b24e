// DemoChain (pixelview/viewer/demo_chain.py), a STAND-IN for the real chain: a ray-traced unit
// sphere with a checker pattern, orbited by the camera parameters and lit with the lighting
// parameters (Lambert with sqrt(N), Blinn-Phong with M and beta). Row 0 of the target holds the
// image top, as the chain's textures do.
uniform vec2 size;
uniform float yaw;
uniform float pitch;
uniform float distance_factor;
uniform float fov;
uniform vec2 pan;
uniform bool ortho;
uniform vec3 background;
uniform vec3 base_color;
uniform int lights;
uniform float N;
uniform float I;
uniform float Ks;
uniform float M;
uniform float beta;
uniform float Ip;
uniform float ambient;
uniform bool normalize_lights;
uniform bool half_lambert;

layout(location = 0) out vec4 lit;
layout(location = 1) out float depth;

const float PI = 3.14159265358979;
const float RADIUS = 0.7;  // inside the fitted view (which fits radius 1)

mat3 rot_y(float a) { float c = cos(a), s = sin(a); return mat3(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c); }
mat3 rot_x(float a) { float c = cos(a), s = sin(a); return mat3(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c); }

vec3 light_dir(int i, int n) {  // Fibonacci directions on the upper half sphere, world space
    float k = (float(i) + 0.5) / float(n);
    float y = 1.0 - k;
    float r = sqrt(max(0.0, 1.0 - y * y));
    float a = float(i) * 2.39996323 + 0.7;
    return normalize(vec3(r * cos(a), y, r * sin(a)) + vec3(0.0, 0.0, 0.35));
}

void main() {
    vec2 p = vec2(gl_FragCoord.x / size.x * 2.0 - 1.0, 1.0 - gl_FragCoord.y / size.y * 2.0);
    float aspect = size.x / size.y;
    float th = tan(radians(fov) * 0.5);
    float d = distance_factor / sin(radians(fov) * 0.5);
    vec3 ro = vec3(0.0);
    vec3 rd = normalize(vec3(p.x * aspect * th, p.y * th, -1.0));
    if (ortho) {
        ro = vec3(p.x * aspect * th * d, p.y * th * d, 0.0);
        rd = vec3(0.0, 0.0, -1.0);
    }
    vec3 c = vec3(-pan.x, -pan.y, -d);
    vec3 oc = ro - c;
    float b = dot(oc, rd);
    float h = b * b - (dot(oc, oc) - RADIUS * RADIUS);
    if (h < 0.0) {
        lit = vec4(background, 1.0);
        depth = 1.0;
        return;
    }
    float t = -b - sqrt(h);
    vec3 pos = ro + rd * t;
    vec3 n = normalize(pos - c);
    mat3 view = rot_x(radians(pitch)) * rot_y(radians(-yaw));
    vec3 wn = transpose(view) * n;
    float lon = atan(wn.z, wn.x);
    float lat = asin(clamp(wn.y, -1.0, 1.0));
    float checker = mod(floor(lon * 6.0 / PI) + floor(lat * 6.0 / PI), 2.0);
    vec3 albedo = base_color * mix(0.45, 1.0, checker);

    vec3 v = normalize(ro - pos);
    float scale = normalize_lights ? 1.0 / float(lights) : 1.0;
    vec3 col = albedo * ambient;
    for (int i = 0; i < lights; ++i) {
        vec3 l = view * light_dir(i, lights);
        float cos_t = dot(n, l);
        float diff = half_lambert ? pow(0.5 * cos_t + 0.5, 2.0) : max(cos_t, 0.0);
        vec3 hv = normalize(l + v);
        float spec = cos_t > 0.0 ? Ks * M * pow(max(dot(n, hv), 0.0), beta) : 0.0;
        col += scale * (albedo * sqrt(N) * I * diff + vec3(Ip * spec));
    }
    lit = vec4(clamp(col, 0.0, 1.0), 1.0);
    depth = clamp((t - (d - RADIUS)) / (2.0 * RADIUS), 0.0, 0.999);
}
