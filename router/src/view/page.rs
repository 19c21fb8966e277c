//! The page, embedded in the binary (no file to install, nothing fetched from elsewhere):
//! one HTML file, one script, one style sheet (docs/VIEW.md, "The page").

/// `GET /`.
pub const INDEX_HTML: &str = include_str!("page/index.html");
/// `GET /view.js`: draws the network on a canvas, listens to the push channel, asks routes.
pub const VIEW_JS: &str = include_str!("page/view.js");
/// `GET /view.css`.
pub const VIEW_CSS: &str = include_str!("page/view.css");
