//! sRGB to CIELAB (D65 white), the colour space of the paper's kart features.

/// CIELAB of an sRGB colour with components in 0..=1: `[L, a, b]`, L in 0..=100.
pub fn srgb_to_lab(rgb: [f32; 3]) -> [f32; 3] {
    lab_of_linear(rgb.map(linear))
}

/// CIELAB of linear-light sRGB components.
fn lab_of_linear([r, g, b]: [f64; 3]) -> [f32; 3] {
    // sRGB primaries to XYZ, normalised by the D65 white point.
    let x = (0.412_456_4 * r + 0.357_576_1 * g + 0.180_437_5 * b) / 0.950_47;
    let y = 0.212_672_9 * r + 0.715_152_2 * g + 0.072_175_0 * b;
    let z = (0.019_333_9 * r + 0.119_192 * g + 0.950_304_1 * b) / 1.088_83;
    let f = |t: f64| {
        const DELTA: f64 = 6.0 / 29.0;
        if t > DELTA * DELTA * DELTA {
            t.cbrt()
        } else {
            t / (3.0 * DELTA * DELTA) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [
        (116.0 * fy - 16.0) as f32,
        (500.0 * (fx - fy)) as f32,
        (200.0 * (fy - fz)) as f32,
    ]
}

/// CIELAB of an 8-bit sRGB colour: [`srgb_to_lab`] of `c / 255`, bit for bit, with the
/// gamma curve read from a table of the 256 values it takes (its `powf` was a tenth of a kart
/// run's time).
pub fn srgb8_to_lab(rgb: [u8; 3]) -> [f32; 3] {
    static LINEAR: std::sync::LazyLock<[f64; 256]> =
        std::sync::LazyLock::new(|| std::array::from_fn(|c| linear(f32::from(c as u8) / 255.0)));
    lab_of_linear(rgb.map(|c| LINEAR[usize::from(c)]))
}

/// The sRGB gamma curve undone: a component in 0..=1 to linear light.
fn linear(c: f32) -> f64 {
    let c = f64::from(c.clamp(0.0, 1.0));
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
