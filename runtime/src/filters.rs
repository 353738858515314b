//! The standard filters, compiled from the workspace `filters.toml` by [`filter!`](crate::filter).

use crate::kernel::FilterKernels;

/// Unit box: exact area coverage.
pub static BOX: &dyn FilterKernels = &crate::filter!("box");
/// Tent (linear B-spline).
pub static TENT: &dyn FilterKernels = &crate::filter!(tent);
/// Quadratic B-spline.
pub static QUADRATIC_BSPLINE: &dyn FilterKernels = &crate::filter!("quadratic-bspline");
/// Cubic B-spline.
pub static CUBIC_BSPLINE: &dyn FilterKernels = &crate::filter!("cubic-bspline");
/// Mitchell–Netravali, B = C = 1/3.
pub static MITCHELL: &dyn FilterKernels = &crate::filter!(mitchell);
/// Catmull–Rom.
pub static CATMULL_ROM: &dyn FilterKernels = &crate::filter!("catmull-rom");
/// Lanczos 2, fitted.
pub static LANCZOS2: &dyn FilterKernels = &crate::filter!(lanczos2);
/// Lanczos 3, fitted.
pub static LANCZOS3: &dyn FilterKernels = &crate::filter!(lanczos3);
/// Gaussian, fitted.
pub static GAUSSIAN: &dyn FilterKernels = &crate::filter!(gaussian);
/// Jinc-jinc radius 2, fitted.
pub static RADIAL2: &dyn FilterKernels = &crate::filter!(radial2);
/// Jinc-jinc radius 3, fitted.
pub static RADIAL3: &dyn FilterKernels = &crate::filter!(radial3);

/// Jinc-jinc radius 2, total degree 3 as in the paper.
pub static RADIAL2_CUBIC: &dyn FilterKernels = &crate::filter!("radial2-cubic");
/// Jinc-jinc radius 3, total degree 3 as in the paper.
pub static RADIAL3_CUBIC: &dyn FilterKernels = &crate::filter!("radial3-cubic");

/// Every standard filter, in order of increasing cost.
pub fn standard() -> &'static [&'static dyn FilterKernels] {
    static ALL: [&dyn FilterKernels; 13] = [
        BOX,
        TENT,
        QUADRATIC_BSPLINE,
        CUBIC_BSPLINE,
        MITCHELL,
        CATMULL_ROM,
        GAUSSIAN,
        LANCZOS2,
        LANCZOS3,
        RADIAL2_CUBIC,
        RADIAL3_CUBIC,
        RADIAL2,
        RADIAL3,
    ];
    &ALL
}

/// A standard filter by name.
pub fn by_name(name: &str) -> Option<&'static dyn FilterKernels> {
    standard().iter().copied().find(|f| f.info().name == name)
}
