//! Geometry shared by the loader and the collision code: the convex hull of a mesh and what MuJoCo 4.0.1
//! derives from it ([`hull`]).

pub mod hull;
