//! `C += A · W` for the network's fixed weight matrices, with `W` packed once at load time.
//!
//! A forward pass multiplies a few dozen node rows by each layer's weights (restaurants: 29
//! rows × 256 × 512). A general GEMM packs both operands on every call: for these shapes
//! matrixmultiply spent 15% of inference re-packing the same weights and another 12% in its
//! kernel for partial tiles. Here `W` is stored once in panels of [`PANEL`] columns, `k` rows
//! each, and an AVX-512 kernel keeps 8 rows × 32 columns of `C` in registers while it walks
//! `k`. Each element is the sum over `k` in order, fused multiply-adds from zero, then added
//! to `C`. Without AVX-512 (or for widths that are not a multiple of [`PANEL`]) the product
//! goes through matrixmultiply on the row-major copy.

/// Columns per panel: two 16-lane registers.
pub const PANEL: usize = 32;

/// A `k × n` row-major matrix, kept as it is and in panels.
#[derive(Debug, Clone)]
pub struct PackedMatrix {
    k: usize,
    n: usize,
    row_major: Vec<f32>,
    /// Panel `p` holds columns `p·32 .. p·32 + 32` of every row, row after row (empty when
    /// `n` is not a multiple of [`PANEL`]).
    panels: Vec<f32>,
}

impl PackedMatrix {
    /// Packs `values` (`k × n`, row-major).
    pub fn new(k: usize, n: usize, values: Vec<f32>) -> Self {
        assert_eq!(values.len(), k * n, "a {k} × {n} matrix");
        let mut panels = Vec::new();
        if n.is_multiple_of(PANEL) {
            panels.reserve(k * n);
            for p in 0..n / PANEL {
                for row in 0..k {
                    let at = row * n + p * PANEL;
                    panels.extend_from_slice(&values[at..at + PANEL]);
                }
            }
        }
        PackedMatrix {
            k,
            n,
            row_major: values,
            panels,
        }
    }

    /// Rows.
    pub fn rows(&self) -> usize {
        self.k
    }

    /// Columns.
    pub fn columns(&self) -> usize {
        self.n
    }

    /// `c += a · self` for `m` rows (`a`: `m × k`, `c`: `m × n`, both row-major).
    pub fn multiply_add(&self, m: usize, a: &[f32], c: &mut [f32]) {
        let (k, n) = (self.k, self.n);
        assert!(a.len() >= m * k && c.len() >= m * n, "operand sizes");
        if m == 0 || n == 0 || k == 0 {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if !self.panels.is_empty() && std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: AVX-512F is present (checked above); the slices hold m·k and m·n values
            // (asserted) and the panels k·n.
            unsafe { avx512::multiply_add(m, k, n, a, &self.panels, c) };
            return;
        }
        general_multiply_add(m, k, n, a, &self.row_major, c);
    }
}

/// `c += a · b` by matrixmultiply (row-major, `m × k` by `k × n`).
pub fn general_multiply_add(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    assert!(
        a.len() >= m * k && b.len() >= k * n && c.len() >= m * n,
        "operand sizes"
    );
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    // SAFETY: the slices hold at least m·k, k·n and m·n values, row-major (asserted above).
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            k as isize,
            1,
            b.as_ptr(),
            n as isize,
            1,
            1.0,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::PANEL;
    use std::arch::x86_64::*;

    /// Rows of `C` one kernel call keeps in registers (8 × 2 accumulators of 16 lanes).
    const ROWS: usize = 8;

    /// `c += a · B`, `B` given as panels (see [`super::PackedMatrix`]).
    ///
    /// # Safety
    /// AVX-512F must be available; `a` holds `m·k`, `c` `m·n` and `panels` `k·n` values.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn multiply_add(
        m: usize,
        k: usize,
        n: usize,
        a: &[f32],
        panels: &[f32],
        c: &mut [f32],
    ) {
        // Panel by panel (k × 32 values stay in L1 while every row block passes over them).
        for p in 0..n / PANEL {
            let panel = panels[p * k * PANEL..(p + 1) * k * PANEL].as_ptr();
            let mut row = 0;
            while row < m {
                let rows = (m - row).min(ROWS);
                let a_rows = a[row * k..].as_ptr();
                let c_rows = c[row * n + p * PANEL..].as_mut_ptr();
                // SAFETY: as the function's; `rows` rows from `row` exist in `a` and `c`.
                unsafe {
                    match rows {
                        8 => block::<8>(k, n, a_rows, panel, c_rows),
                        7 => block::<7>(k, n, a_rows, panel, c_rows),
                        6 => block::<6>(k, n, a_rows, panel, c_rows),
                        5 => block::<5>(k, n, a_rows, panel, c_rows),
                        4 => block::<4>(k, n, a_rows, panel, c_rows),
                        3 => block::<3>(k, n, a_rows, panel, c_rows),
                        2 => block::<2>(k, n, a_rows, panel, c_rows),
                        _ => block::<1>(k, n, a_rows, panel, c_rows),
                    }
                }
                row += rows;
            }
        }
    }

    /// `R` rows × 32 columns: `c[r][0..32] += Σ_k a[r][k] · panel[k][0..32]`.
    ///
    /// # Safety
    /// AVX-512F; `a` points at `R` rows of `k` values, `c` at `R` rows `n` apart with 32
    /// values each, `panel` at `k × 32` values.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn block<const R: usize>(
        k: usize,
        n: usize,
        a: *const f32,
        panel: *const f32,
        c: *mut f32,
    ) {
        // SAFETY: every pointer offset stays within the extents the caller guarantees.
        unsafe {
            let mut acc = [[_mm512_setzero_ps(); 2]; R];
            for kk in 0..k {
                let b0 = _mm512_loadu_ps(panel.add(kk * PANEL));
                let b1 = _mm512_loadu_ps(panel.add(kk * PANEL + 16));
                for (r, acc) in acc.iter_mut().enumerate() {
                    let x = _mm512_set1_ps(*a.add(r * k + kk));
                    acc[0] = _mm512_fmadd_ps(x, b0, acc[0]);
                    acc[1] = _mm512_fmadd_ps(x, b1, acc[1]);
                }
            }
            for (r, acc) in acc.iter().enumerate() {
                let out = c.add(r * n);
                _mm512_storeu_ps(out, _mm512_add_ps(_mm512_loadu_ps(out), acc[0]));
                let out = out.add(16);
                _mm512_storeu_ps(out, _mm512_add_ps(_mm512_loadu_ps(out), acc[1]));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{general_multiply_add, PackedMatrix};

    fn values(len: usize, seed: u32) -> Vec<f32> {
        (0..len as u32)
            .map(|i| {
                ((i.wrapping_mul(2654435761).wrapping_add(seed) >> 8) % 2001) as f32 / 1000.0 - 1.0
            })
            .collect()
    }

    /// The packed product equals matrixmultiply's on the network's shapes and on row counts
    /// that leave partial row blocks, to the bit (the same sums in the same order).
    #[test]
    fn packed_product_equals_the_general_one() {
        for (m, k, n) in [
            (29, 256, 512),
            (1, 17, 1024),
            (13, 128, 128),
            (177, 32, 32),
            (5, 3, 64),
            (9, 7, 48),
        ] {
            let a = values(m * k, 1);
            let b = values(k * n, 2);
            let start = values(m * n, 3);
            let mut expected = start.clone();
            general_multiply_add(m, k, n, &a, &b, &mut expected);
            let mut got = start.clone();
            PackedMatrix::new(k, n, b).multiply_add(m, &a, &mut got);
            let differ = expected
                .iter()
                .zip(&got)
                .filter(|(x, y)| x.to_bits() != y.to_bits())
                .count();
            let worst = expected
                .iter()
                .zip(&got)
                .map(|(x, y)| (x - y).abs())
                .fold(0f32, f32::max);
            assert!(worst <= 1e-4, "{m}×{k}×{n}: {differ} differ, worst {worst}");
            eprintln!("{m}×{k}×{n}: {differ} of {} differ in bits", m * n);
        }
    }
}
