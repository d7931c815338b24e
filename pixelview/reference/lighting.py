"""Stage 0 (position reconstruction) and stage 1 (lighting, paper section 3.1) in float64.

``shade`` implements eq. (1) (Lambert diffuse with scatter control sqrt(N), or half-Lambert),
eq. (3) (half vector), eq. (2) (Blinn-Phong specular with occlusion M) and 3.1.4 (ambient plus
the sum over lights), with every guard of ``docs/algorithm.md`` (Decision (guards)).
"""

from __future__ import annotations

import math

import numpy as np

from ..params import LightingParams, toon_thresholds
from .color import srgb_decode

#: below this length a vector counts as zero (``normalize`` undefined, GLSL 4.60 8.5)
ZERO_LENGTH = 1e-12


def reconstruct_positions(depth, fov_y_deg: float, aspect: float,
                          ortho_half_height: float | None = None,
                          pixel_offset=(0, 0)) -> np.ndarray:
    """View-space positions (H x W x 3) of the pixels from linear depth ``z`` (stage 0).

    ``ndc = ((x + 0.5) / W * 2 - 1, 1 - (y + 0.5) / H * 2)`` (y-down image, row 0 at the top);
    perspective: ``p = (ndc.x tan(fovx/2) z, ndc.y tan(fovy/2) z, -z)`` with
    ``tan(fovx/2) = aspect * tan(fovy/2)``; orthographic (``ortho_half_height`` given):
    ``p = (ndc.x * aspect * half_height, ndc.y * half_height, -z)``. ``aspect`` is W / H of the
    viewport. Background pixels (``z = 0``) get ``(0, 0, 0)`` in perspective. ``pixel_offset``:
    the lens shift of a snapped camera (pixel ``(x, y)`` is reconstructed as ``(x, y) +
    pixel_offset`` of the unshifted frustum).
    """
    z = np.asarray(depth, dtype=np.float64)
    H, W = z.shape
    ndc_x = (np.arange(W, dtype=np.float64) + pixel_offset[0] + 0.5) / W * 2.0 - 1.0
    ndc_y = 1.0 - (np.arange(H, dtype=np.float64) + pixel_offset[1] + 0.5) / H * 2.0
    nx = np.broadcast_to(ndc_x[None, :], (H, W))
    ny = np.broadcast_to(ndc_y[:, None], (H, W))
    p = np.empty((H, W, 3), dtype=np.float64)
    if ortho_half_height is None:
        ty = math.tan(math.radians(fov_y_deg) / 2.0)
        tx = aspect * ty
        p[..., 0] = nx * tx * z
        p[..., 1] = ny * ty * z
    else:
        hh = float(ortho_half_height)
        p[..., 0] = nx * (aspect * hh)
        p[..., 1] = ny * hh
    p[..., 2] = -z
    return p


def _normalize(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``v / |v|``; where ``|v| < ZERO_LENGTH`` or ``v`` is not finite, ``fallback``."""
    n = np.sqrt(np.sum(v * v, axis=-1, keepdims=True))
    ok = np.isfinite(n) & (n >= ZERO_LENGTH)
    safe = np.where(ok, n, 1.0)
    return np.where(ok, v / safe, fallback)


def _pow_guarded(base: np.ndarray, beta: float) -> np.ndarray:
    """``base^beta`` with the base clamped to >= 0, ``pow(x, 0) = 1`` (also for x = 0) and
    ``pow(0, beta > 0) = 0`` (GLSL 4.60 8.2 leaves these undefined)."""
    b = np.maximum(base, 0.0)
    if beta == 0.0:
        return np.ones_like(b)
    return np.where(b > 0.0, np.power(np.where(b > 0.0, b, 1.0), beta), 0.0)


#: a toon softness below this is a hard step (docs/toon.md): smoothstep is undefined for
#: e0 >= e1, and float32 cannot tell t - s/2 from t + s/2 for a tinier s
TOON_SOFT_MIN = 1e-4


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    """GLSL's smoothstep: ``t = clamp((x - e0) / (e1 - e0), 0, 1)``, ``t^2 (3 - 2 t)``."""
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def toon_band(c: np.ndarray, params: LightingParams) -> np.ndarray:
    """(T1) of docs/toon.md: ``c`` quantised into ``toon_bands`` levels ``k / (bands - 1)``,
    ``b(c) = (1 / (bands - 1)) sum_k step_s(t_k, c)`` with ``step_s`` the smoothstep of width
    ``s = toon_softness`` centred on the edge ``t_k`` (a hard step ``c >= t_k`` for s = 0)."""
    ts = toon_thresholds(params)
    if not ts:
        return c
    s = float(params.toon_softness)
    b = np.zeros_like(c)
    for t in ts:
        b = b + (smoothstep(t - 0.5 * s, t + 0.5 * s, c) if s >= TOON_SOFT_MIN
                 else (c >= t).astype(np.float64))
    return b / len(ts)


def toon_even(c: np.ndarray, n, softness: float) -> np.ndarray:
    """(T1) with the ``n - 1`` evenly spaced edges ``k / n`` (``n`` per pixel, >= 2): an
    object's own band count (docs/objects.md)."""
    n = np.maximum(np.asarray(n, np.int64), 2)
    b = np.zeros_like(c)
    for k in range(1, int(n.max())):
        t = k / n
        e = smoothstep(t - 0.5 * softness, t + 0.5 * softness, c) if softness >= TOON_SOFT_MIN \
            else (c >= t).astype(np.float64)
        b = b + np.where(k < n, e, 0.0)
    return b / (n - 1)


def rim_term(n: np.ndarray, v: np.ndarray, params: LightingParams) -> np.ndarray:
    """(T2) of docs/toon.md: ``rim * rim_color_lin * (1 - max(n.v, 0))^rim_power`` (H x W x 3)."""
    f = 1.0 - np.maximum(np.sum(n * v, axis=-1), 0.0)
    col = params.rim * srgb_decode(np.asarray(params.rim_color, np.float64))
    return _pow_guarded(f, float(params.rim_power))[..., None] * col


def shade(albedo_lin, normal, position, coverage, light_pos, light_I, light_Ip,
          params: LightingParams, ortho: bool, scene_radius: float,
          bands=None) -> np.ndarray:
    """Linear radiance ``lit`` (H x W x 3, not clamped) of every pixel (stage 1).

    Inputs: ``albedo_lin`` H x W x 3 linear kd; ``normal`` H x W x 3 view-space shading normals
    (normalised here; a zero or non-finite normal uses ``v^``); ``position`` H x W x 3 view-space
    points; ``coverage`` H x W bool (False = background, lit 0); ``light_pos`` (n, 3) view-space
    light positions; ``light_I``, ``light_Ip`` (n,) the per-light intensities already scaled by
    the caller (``I * d_i^2 / n``, ``Ip / n``); ``ortho`` picks ``v^ = (0, 0, 1)``;
    ``scene_radius`` sets the ``r^2`` clamp ``(1e-3 * scene_radius)^2``.

    Per light ``i``: ``l = q_i - p``, ``l^ = l / |l|`` (``n`` when ``|l|^2 <= (1e-3 R)^2``),
    ``r^2 = max(|l|^2, (1e-3 R)^2)``;
    eq. (1) ``Ld = sqrt(N) kd (I_i / r^2) max(n.l^, 0)`` (half-Lambert: ``(0.5 n.l^ + 0.5)^2``);
    eq. (3) ``H = normalize(l^ + v^)`` (``n`` when ``|l^ + v^| <= 1e-4``);
    eq. (2) ``Ls = M Ks Ip_i cos(alpha)^beta``, ``cos(alpha) = max(n.H, 0)`` (alpha 'normal') or
    ``max(v^.H, 0)`` ('view'), and ``Ls = 0`` where ``n.l^ <= 0``;
    3.1.4 ``lit = ambient kd + sum_i (Ld + Ls)``, specular white;
    options (docs/toon.md): ``cos(theta)`` through the toon bands (T1) and the rim term (T2);
    ``bands`` (H x W int, docs/objects.md): per-pixel band counts of per-object settings.
    """
    kd = np.asarray(albedo_lin, dtype=np.float64)
    p = np.asarray(position, dtype=np.float64)
    cov = np.asarray(coverage, dtype=bool)
    qs = np.asarray(light_pos, dtype=np.float64).reshape(-1, 3)
    Is = np.asarray(light_I, dtype=np.float64).reshape(-1)
    Ips = np.asarray(light_Ip, dtype=np.float64).reshape(-1)
    if not (len(qs) == len(Is) == len(Ips)):
        raise ValueError("light_pos, light_I and light_Ip must have one entry per light")

    if ortho:
        v = np.broadcast_to(np.array([0.0, 0.0, 1.0]), p.shape)
    else:
        v = _normalize(-p, np.array([0.0, 0.0, 1.0]))
    n = _normalize(np.asarray(normal, dtype=np.float64), v)

    r2_min = (1e-3 * float(scene_radius)) ** 2
    sqrtN = math.sqrt(params.N)
    lit = params.ambient * kd
    for q, I_i, Ip_i in zip(qs, Is, Ips):
        l = q - p
        r2 = np.sum(l * l, axis=-1)
        # within the clamp radius the light is at the surface: its direction is the normal
        l_hat = np.where((r2 > r2_min)[..., None], _normalize(l, n), n)
        ndl = np.sum(n * l_hat, axis=-1)
        if params.half_lambert:
            cos_t = (0.5 * ndl + 0.5) ** 2
        else:
            cos_t = np.maximum(ndl, 0.0)
        chain = toon_band(cos_t, params) if params.toon_bands >= 2 else cos_t
        if bands is None:
            cos_t = chain
        else:     # per-object bands: -1 the chain's, 0 off, n >= 2 evenly spaced
            own = toon_even(cos_t, np.where(bands >= 2, bands, 2), params.toon_softness)
            cos_t = np.where(bands < 0, chain, np.where(bands == 0, cos_t, own))
        Ld = sqrtN * kd * (I_i / np.maximum(r2, r2_min) * cos_t)[..., None]
        # eq. (3); where l^ + v^ is shorter than 1e-4 its direction is float32 rounding noise
        hv = l_hat + v
        hl = np.sqrt(np.sum(hv * hv, axis=-1, keepdims=True))
        h = np.where(hl > 1e-4, hv / np.where(hl > 0, hl, 1.0), n)
        if params.alpha == "normal":
            cos_a = np.maximum(np.sum(n * h, axis=-1), 0.0)
        else:
            cos_a = np.maximum(np.sum(v * h, axis=-1), 0.0)
        Ls = params.M * params.Ks * Ip_i * _pow_guarded(cos_a, float(params.beta))
        Ls = np.where(ndl > 0.0, Ls, 0.0)
        lit = lit + Ld + Ls[..., None]
    if params.rim > 0.0:
        lit = lit + rim_term(n, v, params)
    return np.where(cov[..., None], lit, 0.0)


def light_intensities(light_pos_world, scene_center, params: LightingParams):
    """Per-light ``(I_i, Ip_i)`` of the spec: ``I_i = I d_i^2 / n``, ``Ip_i = Ip / n``, ``d_i`` the
    light's distance to the scene centre, ``n`` the light count with ``lighting.normalize``
    (else 1)."""
    q = np.asarray(light_pos_world, dtype=np.float64).reshape(-1, 3)
    c = np.asarray(scene_center, dtype=np.float64).reshape(3)
    d2 = np.sum((q - c) ** 2, axis=-1)
    count = len(q) if params.normalize else 1
    return params.I * d2 / count, np.full(len(q), params.Ip / count)


def lit_of_frame(frame, params: LightingParams, bands=None) -> np.ndarray:
    """Stage 1 in float64 from a GPU frame's own G-buffer (rendered with
    ``RenderRequest.everything()``): the albedo codes, the view-space normals and the depth it
    rasterised, its camera and lights.
    The reference has no rasteriser; this is how the lighting is judged on real renders."""
    cam = frame.camera
    depth = frame.read("depth").astype(np.float64)
    normal = frame.read("normal").astype(np.float64)
    albedo = srgb_decode(frame.read("albedo")[..., :3].astype(np.float64))
    w, h = frame.size
    kw = {"ortho_half_height": cam.half_height} if cam.ortho else {}
    pos = reconstruct_positions(depth, cam.fovy, w / h, **kw)
    lights = frame.light_set
    return shade(albedo, normal, pos, depth > 0, cam.to_view(lights.positions), lights.I,
                 lights.Ip, params, cam.ortho, cam.scene_radius, bands=bands)
