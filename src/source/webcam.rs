//! USB webcams through V4L2 (the `v4l` crate; needs libclang at build time for its bindings, so it
//! sits behind the `webcam` feature). Asks for MJPEG at the requested size (most UVC webcams,
//! the paper's C930e among them, deliver 1280×720 at 30 fps only as MJPEG) and falls back to YUYV.

use super::{FrameSource, SourceError, WebcamFormat};
use image::RgbImage;
use v4l::buffer::Type;
use v4l::io::mmap::Stream;
use v4l::io::traits::CaptureStream;
use v4l::video::Capture;
use v4l::{Device, FourCC};

/// An open webcam streaming through memory-mapped buffers.
pub struct Webcam {
    index: u32,
    stream: Stream<'static>,
    width: u32,
    height: u32,
    fourcc: FourCC,
    // Keep the device open while the stream runs.
    _device: Device,
}

impl Webcam {
    /// Open `/dev/videoN`, optionally at `size` and in `format` (MJPEG, then YUYV, when None).
    ///
    /// # Errors
    /// No such camera, or one that does not stream a format we decode.
    pub fn open(
        index: u32,
        size: Option<(u32, u32)>,
        format: Option<WebcamFormat>,
    ) -> Result<Self, SourceError> {
        let cam = |why: String| SourceError::Camera(format!("/dev/video{index}: {why}"));
        let dev = Device::new(index as usize).map_err(|_| SourceError::NoCamera(index))?;
        let mut fmt = dev.format().map_err(|e| cam(e.to_string()))?;
        if let Some((w, h)) = size {
            fmt.width = w;
            fmt.height = h;
        }
        let mut chosen = None;
        let wanted: Vec<FourCC> = match format {
            Some(WebcamFormat::Mjpeg) => vec![FourCC::new(b"MJPG")],
            Some(WebcamFormat::Yuyv) => vec![FourCC::new(b"YUYV")],
            None => vec![FourCC::new(b"MJPG"), FourCC::new(b"YUYV")],
        };
        for fourcc in wanted {
            fmt.fourcc = fourcc;
            if let Ok(f) = dev.set_format(&fmt) {
                if f.fourcc == fourcc {
                    chosen = Some(f);
                    break;
                }
            }
        }
        let f =
            chosen.ok_or_else(|| cam("does not stream the asked format (MJPEG or YUYV)".into()))?;
        let mut stream =
            Stream::with_buffers(&dev, Type::VideoCapture, 4).map_err(|e| cam(e.to_string()))?;
        stream.set_timeout(std::time::Duration::from_secs(2));
        Ok(Self {
            index,
            stream,
            width: f.width,
            height: f.height,
            fourcc: f.fourcc,
            _device: dev,
        })
    }
}

/// YUYV 4:2:2 to RGB (BT.601, limited range).
fn yuyv_to_rgb(data: &[u8], w: u32, h: u32) -> Option<RgbImage> {
    let (w, h) = (w as usize, h as usize);
    if data.len() < w * h * 2 {
        return None;
    }
    let mut out = vec![0u8; w * h * 3];
    for (i, px) in data[..w * h * 2].chunks_exact(4).enumerate() {
        let (y0, u, y1, v) = (
            f32::from(px[0]),
            f32::from(px[1]) - 128.0,
            f32::from(px[2]),
            f32::from(px[3]) - 128.0,
        );
        for (k, y) in [y0, y1].into_iter().enumerate() {
            let c = 1.164 * (y - 16.0);
            let rgb = [c + 1.596 * v, c - 0.392 * u - 0.813 * v, c + 2.017 * u];
            for (j, x) in rgb.into_iter().enumerate() {
                out[(2 * i + k) * 3 + j] = x.round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    RgbImage::from_raw(w as u32, h as u32, out)
}

impl FrameSource for Webcam {
    fn next_frame(&mut self) -> Result<RgbImage, SourceError> {
        let (buf, meta) = self
            .stream
            .next()
            .map_err(|e| SourceError::Camera(format!("/dev/video{}: {e}", self.index)))?;
        let bytes = &buf[..(meta.bytesused as usize).min(buf.len())];
        if self.fourcc == FourCC::new(b"MJPG") {
            image::load_from_memory_with_format(bytes, image::ImageFormat::Jpeg)
                .map(|i| i.to_rgb8())
                .map_err(|e| SourceError::Decode {
                    what: format!("a frame of /dev/video{}", self.index),
                    why: e.to_string(),
                })
        } else {
            yuyv_to_rgb(bytes, self.width, self.height).ok_or_else(|| SourceError::Decode {
                what: format!("a frame of /dev/video{}", self.index),
                why: "short YUYV buffer".into(),
            })
        }
    }

    fn describe(&self) -> String {
        format!(
            "/dev/video{} {}x{} {}",
            self.index, self.width, self.height, self.fourcc
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yuyv_grey_and_colour() {
        // Two pixels of mid grey, two of pure-ish red.
        let grey = yuyv_to_rgb(&[126, 128, 126, 128], 2, 1).unwrap();
        assert!(grey
            .pixels()
            .all(|p| (i32::from(p[0]) - 128).abs() <= 2 && p[0] == p[1]));
        let red = yuyv_to_rgb(&[81, 90, 81, 240], 2, 1).unwrap();
        let p = red.get_pixel(0, 0);
        assert!(p[0] > 230 && p[1] < 20 && p[2] < 20, "{p:?}");
    }
}
