#pragma once
/// @file GLSL 3.30 sources of the renderer's one program: flat per-face diffuse
/// light, procedural surface looks and a mild Blinn-Phong highlight.
///
/// Every texture value is a pure function of the fragment's position p_O in the
/// texture frame O of its mesh (metres), the face normal n_O, the mesh's look,
/// seed, base colour and size: integer hashes (uint ops), no texture uploads and
/// no fract(sin()), so a scene renders to the same bytes on every run. Frames:
/// B bin, O texture frame of the mesh being drawn (RenderMesh::X_BO).

namespace stowsim::sim::internal {

/// The per-face terms are computed from the provoking vertex and passed `flat`,
/// so diffuse shading is exactly constant per face. The normal is flipped
/// toward the camera (two-sided lighting); for a planar face the flip test
/// gives the same answer at every vertex.
inline constexpr char kSurfaceVertexShader[] = R"glsl(#version 330 core
layout(location = 0) in vec3 p_B;
layout(location = 1) in vec3 n_B;
uniform mat4 clip_from_B;
uniform mat4 O_from_B;
uniform vec3 p_BC;
uniform vec3 to_light_B;
uniform float intensity;
out vec3 p_O;
out vec3 p_B_fragment;
flat out vec3 n_O;
flat out vec3 n_toward_camera_B;
flat out float diffuse;
void main() {
  gl_Position = clip_from_B * vec4(p_B, 1.0);
  vec3 n = dot(n_B, p_BC - p_B) < 0.0 ? -n_B : n_B;
  diffuse = intensity * max(dot(n, to_light_B), 0.0);
  n_toward_camera_B = n;
  n_O = mat3(O_from_B) * n_B;
  p_O = (O_from_B * vec4(p_B, 1.0)).xyz;
  p_B_fragment = p_B;
}
)glsl";

/// Looks, numbered as sim::SurfaceLook. Attachment 0 holds colour in B, G, R
/// order so that reading it back as GL_RGB gives OpenCV's BGR bytes;
/// attachment 1 is the R8 mask (id / 255 converts back to exactly id).
inline constexpr char kSurfaceFragmentShader[] = R"glsl(#version 330 core
in vec3 p_O;
in vec3 p_B_fragment;
flat in vec3 n_O;
flat in vec3 n_toward_camera_B;
flat in float diffuse;
const int look = LOOK;  // #define LOOK is inserted by the renderer
uniform uint seed;
uniform vec3 base_color;
uniform vec3 half_size_O;
uniform vec3 p_BC;
uniform vec3 to_light_B;
uniform float ambient;
uniform float intensity;
uniform float mask_value;
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_mask;

const int kFlat = 0;
const int kPrintedBox = 1;
const int kCardboard = 2;
const int kGlossyPlastic = 3;
const int kBookCover = 4;
const int kPlainMatte = 5;
const int kFabric = 6;
const int kPlastic = 7;

// Integer hash (lowbias32, Wellons): full avalanche on 32 bits.
uint Hash(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
uint Hash(uint s, int a) { return Hash(s ^ (uint(a) * 0x9e3779b9u)); }
uint Hash(uint s, ivec2 c) { return Hash(Hash(s, c.x) + uint(c.y) * 0x85ebca6bu); }
// Uniform in [0, 1) from the top 24 bits (exact in float).
float Unit(uint h) { return float(h >> 8) * (1.0 / 16777216.0); }

// Value noise in [0, 1] with a smoothstep fade, lattice spacing 1 in p.
float ValueNoise(vec2 p, uint s) {
  vec2 i = floor(p);
  vec2 f = p - i;
  ivec2 c = ivec2(i);
  f = f * f * (3.0 - 2.0 * f);
  float a = Unit(Hash(s, c));
  float b = Unit(Hash(s, c + ivec2(1, 0)));
  float d = Unit(Hash(s, c + ivec2(0, 1)));
  float e = Unit(Hash(s, c + ivec2(1, 1)));
  return mix(mix(a, b, f.x), mix(d, e, f.x), f.y);
}

// Printing and packaging colours: desaturated and darkened toward grey.
vec3 Muted(vec3 c) {
  float grey = dot(c, vec3(0.30, 0.59, 0.11));
  return mix(vec3(grey), c, 0.55) * 0.85 + 0.03;
}
vec3 HashColor(uint h) {
  return Muted(vec3(Unit(Hash(h, 1)), Unit(Hash(h, 2)), Unit(Hash(h, 3))));
}

bool Inside(vec2 q, vec2 lo, vec2 hi) {
  return all(greaterThanEqual(q, lo)) && all(lessThan(q, hi));
}

// Rows of dark rectangles ("words"): 1 on ink. q is measured from the block's
// top-left corner in metres, `width` the block width, `pitch` the row pitch.
float Text(vec2 q, float width, float pitch, uint s) {
  float row = floor(q.y / pitch);
  float fy = q.y / pitch - row;
  uint row_hash = Hash(s, int(row));
  float line_end = width * mix(0.35, 1.0, Unit(row_hash));
  float char_w = pitch * 0.55;
  float col = floor(q.x / char_w);
  float fx = q.x / char_w - col;
  uint c = Hash(row_hash, int(col));
  // Spaces, letter gaps, x-height letters and ascenders.
  bool space = (c & 0xffu) < 48u;
  float top = (c & 0x100u) != 0u ? 0.15 : 0.3;
  bool ink = !space && fx < 0.78 && fy > top && fy < 0.7 && q.x < line_end;
  return ink ? 1.0 : 0.0;
}

// A barcode of seeded bar widths: 1 on a dark bar. q in [0, 1)^2 of the code.
float Barcode(vec2 q, uint s) {
  float module_index = floor(q.x * 48.0);
  bool bar = (Hash(s, int(module_index)) & 3u) < 2u;
  return bar && q.y < 0.85 ? 1.0 : 0.0;
}

// A label: a paper rectangle with text rows and, per seed, a barcode.
// Returns the colour inside the label; `inside` says whether uv is in it.
vec3 Label(vec2 uv, vec2 lo, vec2 hi, float pitch, uint s, vec3 paper, out bool inside) {
  inside = Inside(uv, lo, hi);
  vec2 size = hi - lo;
  vec2 q = vec2(uv.x - lo.x, hi.y - uv.y);  // from the top-left, y down
  vec3 ink = vec3(0.08, 0.08, 0.09);
  float margin = 0.12 * min(size.x, size.y);
  bool has_barcode = (s & 1u) != 0u && size.y > 6.0 * pitch;
  float text_bottom = has_barcode ? size.y * 0.62 : size.y - margin;
  vec3 c = paper;
  if (q.x > margin && q.y > margin && q.y < text_bottom) {
    c = mix(c, ink, Text(q - margin, size.x - 2.0 * margin, pitch, s));
  }
  vec2 bar_lo = vec2(margin, size.y * 0.68);
  vec2 bar_hi = vec2(min(size.x - margin, margin + 0.45 * size.x), size.y - margin);
  if (has_barcode && Inside(q, bar_lo, bar_hi)) {
    c = mix(c, ink, Barcode((q - bar_lo) / (bar_hi - bar_lo), Hash(s, 7)));
  }
  return c;
}

// Coordinates on the face the fragment lies on: the two axes of O other than
// the normal's dominant one, the face's half extents along them, and a seed
// per face (six faces: axis and sign).
void FaceFrame(out vec2 uv, out vec2 extent, out uint face_seed) {
  vec3 a = abs(n_O);
  int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  if (axis == 0) {
    uv = p_O.yz;
    extent = half_size_O.yz;
  } else if (axis == 1) {
    uv = p_O.xz;
    extent = half_size_O.xz;
  } else {
    uv = p_O.xy;
    extent = half_size_O.xy;
  }
  face_seed = Hash(seed, 2 * axis + (n_O[axis] > 0.0 ? 1 : 0));
}

// Returns the albedo; sets the specular strength and exponent.
vec3 Albedo(out float specular, out float shininess) {
  specular = 0.0;
  shininess = 16.0;
  if (look == kFlat) return base_color;
  vec2 uv;
  vec2 extent;
  uint s;
  FaceFrame(uv, extent, s);
  vec3 base = Muted(base_color);
  float mottle = ValueNoise(uv * 40.0, seed);
  bool inside;
  if (look == kPrintedBox) {
    specular = 0.08;
    vec3 c = base * (0.95 + 0.08 * mottle);
    // A stripe band across the face in a second colour.
    float band_at = mix(-0.7, 0.5, Unit(Hash(s, 11))) * extent.y;
    float band_w = mix(0.1, 0.35, Unit(Hash(s, 12))) * extent.y;
    if ((s & 6u) != 0u && uv.y > band_at && uv.y < band_at + band_w) c = HashColor(Hash(seed, 13));
    // Large title lettering in a contrasting tone.
    vec2 title_lo = vec2(-0.8 * extent.x, 0.45 * extent.y);
    float title_pitch = mix(0.012, 0.02, Unit(Hash(s, 14)));
    if ((s & 8u) != 0u && uv.y > title_lo.y && uv.y < 0.9 * extent.y) {
      vec2 q = vec2(uv.x - title_lo.x, 0.9 * extent.y - uv.y);
      c = mix(c, base * 0.35, Text(q, 1.6 * extent.x, title_pitch, Hash(s, 15)));
    }
    vec2 lo = vec2(mix(-0.85, -0.2, Unit(Hash(s, 16))), mix(-0.85, -0.3, Unit(Hash(s, 17))));
    vec2 hi = lo + vec2(mix(0.5, 1.0, Unit(Hash(s, 18))), mix(0.45, 0.9, Unit(Hash(s, 19))));
    hi = min(hi, vec2(0.9));
    vec3 label = Label(uv, lo * extent, hi * extent, mix(0.004, 0.007, Unit(Hash(s, 20))), s,
                       vec3(0.86, 0.85, 0.80), inside);
    return inside && (s & 16u) != 0u ? label : c;
  }
  if (look == kCardboard) {
    specular = 0.02;
    vec3 brown = vec3(0.58, 0.44, 0.30) * mix(0.85, 1.1, Unit(Hash(seed, 21)));
    // Fibres: fine noise slightly stretched along one axis, plus broad mottling.
    float fibre = ValueNoise(vec2(uv.x * 700.0, uv.y * 250.0), seed);
    vec3 c = brown * (0.93 + 0.07 * fibre) * (0.9 + 0.14 * mottle);
    // Tape along the middle of one face pair.
    if ((s & 3u) == 0u && abs(uv.x) < 0.2 * extent.x) c = vec3(0.66, 0.55, 0.40);
    vec2 lo = vec2(mix(-0.8, 0.0, Unit(Hash(s, 22))), mix(-0.8, 0.0, Unit(Hash(s, 23))));
    vec2 hi = min(lo + vec2(1.0, 0.8), vec2(0.9));
    vec3 label = Label(uv, lo * extent, hi * extent, 0.004, s, vec3(0.88, 0.87, 0.84), inside);
    return inside && (s & 4u) == 0u ? label : c;
  }
  if (look == kGlossyPlastic) {
    specular = 0.35;
    shininess = 48.0;
    // Film wrinkles darken and lighten the print a little.
    float wrinkle = ValueNoise(uv * vec2(30.0, 90.0), Hash(seed, 31));
    vec3 c = base * (0.85 + 0.25 * wrinkle);
    vec2 lo = vec2(-0.7, -0.6);
    vec2 hi = vec2(0.7, 0.6);
    if (Inside(uv, lo * extent, hi * extent) && (s & 1u) != 0u) {
      vec2 q = vec2(uv.x - lo.x * extent.x, hi.y * extent.y - uv.y);
      float pitch = mix(0.006, 0.014, Unit(Hash(s, 32)));
      c = mix(c, mix(base * 0.3, vec3(0.9), float(s & 2u) * 0.5),
              Text(q, 1.4 * extent.x, pitch, Hash(s, 33)));
    }
    return c;
  }
  if (look == kBookCover) {
    specular = 0.05;
    vec3 c = base * (0.95 + 0.08 * mottle);
    // Cover blocks: a band in a second colour, title and author lines.
    float band_at = mix(-0.5, 0.3, Unit(Hash(seed, 41))) * extent.y;
    if (uv.y > band_at && uv.y < band_at + 0.3 * extent.y) c = HashColor(Hash(seed, 42));
    vec3 ink = (s & 1u) != 0u ? vec3(0.9, 0.88, 0.82) : base * 0.3;
    vec2 q = vec2(uv.x + 0.8 * extent.x, 0.85 * extent.y - uv.y);
    if (uv.y < 0.85 * extent.y && uv.y > 0.5 * extent.y) {
      c = mix(c, ink, Text(q, 1.6 * extent.x, 0.014, Hash(seed, 43)));
    }
    if (uv.y < -0.6 * extent.y && uv.y > -0.8 * extent.y) {
      q.y = -0.6 * extent.y - uv.y;
      c = mix(c, ink, Text(q, 1.2 * extent.x, 0.006, Hash(seed, 44)));
    }
    return c;
  }
  if (look == kPlainMatte) {
    specular = 0.03;
    return base * (0.92 + 0.12 * mottle);
  }
  if (look == kFabric) {
    specular = 0.01;
    // Plain weave: threads 3 mm apart, over and under in a checkerboard.
    vec2 t = uv / 0.003;
    vec2 cell = floor(t);
    vec2 f = t - cell;
    bool warp_over = ((int(cell.x) + int(cell.y)) & 1) == 0;
    float across = warp_over ? f.x : f.y;
    float thread = 1.0 - 0.6 * (2.0 * across - 1.0) * (2.0 * across - 1.0);
    uint thread_id = Hash(seed, warp_over ? int(cell.x) : int(cell.y) + 65536);
    float slub = 0.94 + 0.12 * Unit(thread_id);
    float low = ValueNoise(uv * 12.0, Hash(seed, 51));
    return base_color * (0.78 + 0.22 * thread) * slub * (0.84 + 0.3 * low);
  }
  // kPlastic: smooth moulded plastic in a muted tone.
  specular = 0.12;
  shininess = 32.0;
  return base * (0.97 + 0.05 * ValueNoise(uv * 25.0, seed));
}

void main() {
  float specular;
  float shininess;
  vec3 albedo = Albedo(specular, shininess);
  vec3 c = albedo * (ambient + diffuse);
  if (specular > 0.0 && diffuse > 0.0) {
    vec3 v = normalize(p_BC - p_B_fragment);
    vec3 h = normalize(to_light_B + v);
    c += vec3(specular * intensity * pow(max(dot(n_toward_camera_B, h), 0.0), shininess));
  }
  out_color = vec4(c.b, c.g, c.r, 1.0);
  out_mask = vec4(mask_value, 0.0, 0.0, 1.0);
}
)glsl";

}  // namespace stowsim::sim::internal
