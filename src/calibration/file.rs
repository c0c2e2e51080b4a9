//! The calibration file: the JSON object `analyze --json` writes under `calibration`, which
//! `ballboy map --calibration`, the app's *Load…* and the live loop read back.

use super::CameraCovariance;
use crate::camera::Camera;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The calibration as written in JSON, enough to rebuild the camera for `map`.
#[derive(Debug, Serialize, Deserialize)]
pub struct CalibrationJson {
    /// Ground homography.
    pub image_from_court: [[f64; 3]; 3],
    /// Focal length, pixels.
    pub focal_px: f64,
    /// Principal point, pixels.
    pub principal_px: [f64; 2],
    /// Radial distortion.
    pub distortion_k1: f64,
    /// Camera position, metres.
    pub position_m: [f64; 3],
    /// Pan, degrees.
    pub pan_deg: f64,
    /// Tilt, degrees.
    pub tilt_deg: f64,
    /// Roll, degrees.
    pub roll_deg: f64,
    /// RMS line-point distance, pixels.
    pub reprojection_rms_px: f64,
    /// Court lines used.
    pub lines_used: usize,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Covariance of the camera's fitted parameters, when the fit could judge it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<CameraCovariance>,
}

/// The `calibration` object of `analyze --json` for a camera and its ground homography (with
/// the fit's covariance and, from it, `uncertainty`: the 1 σ of the camera's position, angles
/// and focal length).
pub fn calibration_value(
    cam: &Camera,
    image_from_court: [[f64; 3]; 3],
    rms_px: f64,
    lines_used: usize,
    covariance: Option<CameraCovariance>,
) -> Value {
    let mut v = serde_json::to_value(CalibrationJson {
        image_from_court,
        focal_px: cam.focal_px,
        principal_px: cam.principal_px,
        distortion_k1: cam.k1,
        position_m: cam.position_m,
        pan_deg: cam.pan_deg,
        tilt_deg: cam.tilt_deg,
        roll_deg: cam.roll_deg,
        reprojection_rms_px: rms_px,
        lines_used,
        width: cam.width,
        height: cam.height,
        covariance,
    })
    .unwrap_or(Value::Null);
    if let (Some(c), Value::Object(m)) = (covariance, &mut v) {
        let s = c.sigmas();
        m.insert(
            "uncertainty".into(),
            serde_json::json!({
                "position_sigma_m": c.position_sigma_m(),
                "pan_tilt_roll_sigma_deg": [s[3], s[4], s[5]],
                "focal_sigma_px": s[6],
            }),
        );
    }
    v
}

/// The camera of a JSON text holding a `calibration` object (`analyze --json`'s output or a
/// calibration saved by the app).
///
/// # Errors
/// Not JSON, or no calibration in it.
pub fn camera_from_json(text: &str) -> Result<Camera, String> {
    calibration_from_json(text).map(|c| c.camera())
}

/// The `calibration` object of a JSON text (see [`camera_from_json`]).
///
/// # Errors
/// Not JSON, or no calibration in it.
pub fn calibration_from_json(text: &str) -> Result<CalibrationJson, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    serde_json::from_value(v.get("calibration").cloned().unwrap_or(Value::Null))
        .map_err(|_| "holds no calibration".to_string())
}

impl CalibrationJson {
    /// The camera it describes.
    pub fn camera(&self) -> Camera {
        Camera {
            width: self.width,
            height: self.height,
            position_m: self.position_m,
            pan_deg: self.pan_deg,
            tilt_deg: self.tilt_deg,
            roll_deg: self.roll_deg,
            focal_px: self.focal_px,
            principal_px: self.principal_px,
            k1: self.distortion_k1,
        }
    }
}
