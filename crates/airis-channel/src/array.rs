//! Uniform planar array (UPA) geometry and steering vectors.
//!
//! Implementation details (model.md, "mmWave channel and IRS"):
//! 1. Element `i = m_r M_c + m_c` (0-based, row-major); rows along z, columns along y.
//! 2. `[a(u)]_i = exp(j 2 pi (l / lambda) (m_c u_y + m_r u_z))` (model.md Eq. C3), where
//!    `u` is the unit vector from the IRS towards the other node, so
//!    `sin(phi) cos(psi) = u_y` and `sin(psi) = u_z`.
//! 3. The phase is linear in `(m_c, m_r)`: with `alpha = 2 pi l u_y` and
//!    `beta = 2 pi l u_z`, `[a]_i = e^{j alpha m_c} e^{j beta m_r}`. The vector is
//!    built from `M_r + M_c` complex exponentials and `M` products.

use airis_geom::Vector3;
use num_complex::Complex64;
use std::f64::consts::PI;

/// A uniform planar IRS array of `rows x cols` elements spaced `spacing` wavelengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Upa {
    /// Rows M_r (along z).
    pub rows: usize,
    /// Columns M_c (along y).
    pub cols: usize,
    /// Element spacing l / lambda, in wavelengths.
    pub spacing_wavelengths: f64,
}

/// The linear phase slopes of a steering vector: `[a]_i = exp(j (alpha m_c + beta m_r))`,
/// in radians per element.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhaseSlope {
    /// Phase step per column, `2 pi l u_y`, in radians.
    pub alpha: f64,
    /// Phase step per row, `2 pi l u_z`, in radians.
    pub beta: f64,
}

impl Upa {
    /// Number of elements M.
    pub fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// Whether the array has no elements (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The phase slopes towards the unit direction `u` (IRS to node).
    #[inline]
    pub fn slope(&self, u: &Vector3) -> PhaseSlope {
        let k = 2.0 * PI * self.spacing_wavelengths;
        PhaseSlope { alpha: k * u.y, beta: k * u.z }
    }

    /// Writes the steering vector towards the unit direction `u` into `out` (length M).
    ///
    /// ```
    /// use airis_channel::Upa;
    /// use airis_geom::Vector3;
    /// use num_complex::Complex64;
    /// let upa = Upa { rows: 2, cols: 3, spacing_wavelengths: 0.5 };
    /// let mut a = vec![Complex64::new(0.0, 0.0); 6];
    /// upa.steering(&Vector3::new(1.0, 0.0, 0.0), &mut a);
    /// // Broadside (u along x): every element has phase 0.
    /// assert!(a.iter().all(|c| (c.re - 1.0).abs() < 1e-12 && c.im.abs() < 1e-12));
    /// ```
    #[inline]
    pub fn steering(&self, u: &Vector3, out: &mut [Complex64]) {
        let s = self.slope(u);
        let col_step = Complex64::from_polar(1.0, s.alpha);
        for r in 0..self.rows {
            let base = r * self.cols;
            let row_phase = s.beta * r as f64;
            let mut c = Complex64::from_polar(1.0, row_phase);
            for m_c in 0..self.cols {
                out[base + m_c] = c;
                // Every 16 elements the exponential is recomputed exactly, so the
                // rounding of the running product cannot accumulate.
                c = if m_c % 16 == 15 {
                    Complex64::from_polar(1.0, row_phase + s.alpha * (m_c + 1) as f64)
                } else {
                    c * col_step
                };
            }
        }
    }
}
