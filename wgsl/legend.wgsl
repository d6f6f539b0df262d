// needs: common shade
// legend.wgsl: the colour bar of the step-cost views and its scale, in a 3x5 pixel font.

// Digits 0-9, 3x5 pixels, rows top to bottom, three bits a row (bit 14 is the top-left pixel).
const GLYPHS = array<u32, 10>(0x7b6fu, 0x2c97u, 0x73e7u, 0x73cfu, 0x5bc9u,
                              0x79cfu, 0x79efu, 0x7249u, 0x7befu, 0x7bcfu);

fn digit_count(v: u32) -> u32 {
    var n = 1u;
    var x = v;
    while (x >= 10u) {
        x /= 10u;
        n++;
    }
    return n;
}

// Whether pixel p (relative to the number's top-left corner) is ink of the decimal number v,
// drawn with font pixels of size s and one blank column between digits.
fn number_ink(v: u32, p: vec2i, s: i32) -> bool {
    if (p.x < 0 || p.y < 0 || p.y >= 5 * s) {
        return false;
    }
    let n = digit_count(v);
    let slot = u32(p.x / (4 * s));
    let col = (p.x / s) % 4;
    if (slot >= n || col == 3) {
        return false;
    }
    var d = v;
    for (var i = 0u; i < n - 1u - slot; i++) {
        d /= 10u;
    }
    let bit = 14u - u32(p.y / s) * 3u - u32(col);
    return ((GLYPHS[d % 10u] >> bit) & 1u) == 1u;
}

fn number_width(v: u32, s: i32) -> i32 {
    return (4 * i32(digit_count(v)) - 1) * s;
}

// The legend over the bottom of the image: a bar from 0 to COST_SCALE steps, labelled at both
// ends and the middle. Returns the colour and whether the legend covers this pixel.
struct Legend {
    colour: vec3f,
    covers: bool,
}

fn legend(pixel: vec2u) -> Legend {
    let res = vec2i(frame.march_size);
    let p = vec2i(pixel);
    let s = max(1, res.y / 90);                  // font pixel size
    let band = 9 * s + 4 * s;                    // bar, gap, digits, margins
    let top = res.y - band;
    if (p.y < top) {
        return Legend(vec3f(0.0), false);
    }
    let left = res.x / 10;
    let right = res.x - res.x / 10;
    let bar_top = top + s;
    let bar_bottom = bar_top + 3 * s;
    if (p.y >= bar_top && p.y < bar_bottom && p.x >= left && p.x < right) {
        let x = f32(p.x - left) / f32(right - left);
        return Legend(cost_colour(u32(x * f32(COST_SCALE))), true);
    }
    let text_top = bar_bottom + s;
    let labels = array<u32, 3>(0u, COST_SCALE / 2u, COST_SCALE);
    let anchors = array<i32, 3>(left, (left + right) / 2, right);
    for (var i = 0u; i < 3u; i++) {
        let w = number_width(labels[i], s);
        let x0 = clamp(anchors[i] - w / 2, 0, res.x - w);
        if (number_ink(labels[i], vec2i(p.x - x0, p.y - text_top), s)) {
            return Legend(vec3f(1.0), true);
        }
    }
    return Legend(vec3f(0.0), true);             // the band's background
}
