//! Water shading (design §1.2.6). So far its CPU half: [`brdf`], the microfacet BRDF, Fresnel,
//! Blinn–Phong and the Atlas subsurface term in plain Rust, the mirror the water shader will be
//! tested against.

pub mod brdf;
