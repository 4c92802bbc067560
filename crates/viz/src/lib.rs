//! Headless pictures: an RGB [`Canvas`] saved as PNG, [`LineChart`]s drawn to PNG or SVG from one
//! layout, colour maps, and z-buffered mesh renderings ([`render`]). Knows meshes and per-vertex
//! values; knows nothing about operators, descriptors or how the values were computed.

pub mod canvas;
pub mod chart;
pub mod colormap;
pub mod error;
pub mod render;
mod surface;
mod text;

pub use canvas::{Canvas, Rgb};
pub use chart::{LineChart, Series};
pub use colormap::{position_colors, Colormap};
pub use error::VizError;
pub use render::{render_views, Camera, RenderOptions, View};
