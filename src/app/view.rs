//! Drawing: the image view with overlays, the top-down court map, the fitness plot.

use super::people::{draw_people, PeopleTrack};
use super::{Frame, PlanView, RobotTrack, Settings};
use crate::calibration::manual::{ClickedPoint, ManualCalibration};
use crate::calibration::Analysis;
use crate::camera::Camera;
use crate::court::{self, Court, CourtPoint};
use crate::robot::mission::KEEP_OUT_SIGMAS;
use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};

/// Zoom and pan of the image view, the clicked point being dragged, and a click waiting for
/// the double-click time to pass.
#[derive(Debug, Clone)]
pub struct ViewState {
    zoom: f32,
    pan: Vec2,
    dragging: Option<usize>,
    drag_moved: bool,
    pending_click: Option<(Pos2, f64)>,
    /// Where the image's pixel (-0.5, -0.5) was drawn last, and its scale (points per pixel).
    pub(crate) drawn: Option<(Pos2, f32)>,
    /// The area the image view had, last drawn.
    pub(crate) area: Rect,
}

impl Default for ViewState {
    /// The whole image in view.
    fn default() -> Self {
        Self {
            zoom: 1.0,
            pan: Vec2::ZERO,
            dragging: None,
            drag_moved: false,
            pending_click: None,
            drawn: None,
            area: Rect::NOTHING,
        }
    }
}

/// What the pointer did in the image view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImageAction {
    /// Nothing for the app.
    None,
    /// While calibrating: a click at this image pixel (the next keypoint).
    Click([f64; 2]),
    /// While calibrating: a click outside the image (no point added).
    Outside,
    /// While calibrating: a clicked point was dragged.
    Moved,
    /// A double-click: fit the image to the view.
    Fit,
}

pub(super) const BEST: Color32 = Color32::from_rgb(255, 40, 40);
pub(super) const POP: Color32 = Color32::from_rgba_premultiplied(160, 60, 200, 120);
pub(super) const OPT: Color32 = Color32::from_rgb(40, 220, 90);
const LINES: Color32 = Color32::from_rgb(255, 200, 0);

/// Points of a court-frame polyline in the image (dense enough to follow lens distortion).
fn project_polyline(
    cam: &Camera,
    pts: &[CourtPoint],
    screen: &dyn Fn(f64, f64) -> Pos2,
) -> Vec<Pos2> {
    let mut out = Vec::new();
    for w in pts.windows(2) {
        let n = 8;
        for k in 0..n {
            let t = f64::from(k) / f64::from(n);
            let p = CourtPoint::new(
                w[0].x + t * (w[1].x - w[0].x),
                w[0].y + t * (w[1].y - w[0].y),
            );
            if let Some(q) = cam.project_ground(p) {
                out.push(screen(q.u, q.v));
            }
        }
    }
    if let Some(last) = pts.last().and_then(|p| cam.project_ground(*p)) {
        out.push(screen(last.u, last.v));
    }
    out
}

/// A ball to draw: pixel, radius (px), court position, label.
type BallMark = ([f64; 2], f64, Option<[f64; 2]>, &'static str);

/// What the image view draws.
pub struct Layers<'a> {
    /// The frame.
    pub frame: Option<&'a Frame>,
    /// Its texture.
    pub texture: Option<&'a egui::TextureHandle>,
    /// The white-line mask as a texture.
    pub mask: Option<&'a egui::TextureHandle>,
    /// The analysis.
    pub analysis: Option<&'a Analysis>,
    /// The robot during a retrieval.
    pub robot: &'a RobotTrack,
    /// The people tracked on court.
    pub people: &'a PeopleTrack,
}

pub(super) const ROBOT: Color32 = Color32::from_rgb(255, 150, 0);
const TRAIL: Color32 = Color32::from_rgb(255, 230, 120);

/// The robot's trail (thin), the path it follows (dashed look: thin orange) and its tracked pose
/// (a disc with a heading tick), drawn through `map` from court metres to the screen.
pub(super) fn draw_robot(
    painter: &egui::Painter,
    robot: &RobotTrack,
    metres_px: f32,
    point: impl Fn(CourtPoint) -> Option<Pos2>,
    polyline: impl Fn(&[CourtPoint]) -> Vec<Pos2>,
) {
    if robot.path.len() >= 2 {
        painter.line(polyline(&robot.path), Stroke::new(1.5, ROBOT));
    }
    if robot.trail.len() >= 2 {
        painter.line(polyline(&robot.trail), Stroke::new(2.5, TRAIL));
    }
    if let Some(p) = robot.tracked {
        let c = CourtPoint::new(p.x_m, p.y_m);
        let ahead = CourtPoint::new(
            p.x_m + 0.3 * p.heading_rad.cos(),
            p.y_m + 0.3 * p.heading_rad.sin(),
        );
        if let (Some(a), Some(b)) = (point(c), point(ahead)) {
            painter.circle_stroke(a, (0.15 * metres_px).max(5.0), Stroke::new(2.5, ROBOT));
            painter.line_segment([a, b], Stroke::new(2.5, ROBOT));
        }
    }
}

const FAMILY: [Color32; 2] = [
    Color32::from_rgb(255, 60, 60),
    Color32::from_rgb(60, 140, 255),
];

/// The frame with zoom (scroll) and pan (drag), and its overlays. While calibrating by clicking
/// (`manual`), a click is the next keypoint and dragging a clicked point moves it.
pub fn image_view_ui(
    ui: &mut egui::Ui,
    view: &mut ViewState,
    mut manual: Option<&mut ManualCalibration>,
    layers: Layers<'_>,
    plan: &PlanView,
    settings: &Settings,
) -> ImageAction {
    let (Some(frame), Some(tex)) = (layers.frame, layers.texture) else {
        ui.label("No image loaded.");
        return ImageAction::None;
    };
    let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
    let (w, h) = (frame.rgb.width() as f32, frame.rgb.height() as f32);
    let fit = (rect.width() / w).min(rect.height() / h);
    let action = view_input(
        ui,
        &resp,
        rect,
        (fit, Vec2::new(w, h)),
        view,
        manual.as_deref_mut(),
    );
    let s = fit * view.zoom;
    let origin = rect.min + view.pan;
    view.drawn = Some((origin, s));
    view.area = rect;
    let screen = |u: f64, v: f64| {
        Pos2::new(
            origin.x + (u as f32 + 0.5) * s,
            origin.y + (v as f32 + 0.5) * s,
        )
    };
    let painter = ui.painter_at(rect);
    painter.image(
        tex.id(),
        Rect::from_min_size(origin, Vec2::new(w * s, h * s)),
        Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
        Color32::WHITE,
    );
    let full = Rect::from_min_size(origin, Vec2::new(w * s, h * s));
    if settings.show_mask {
        if let Some(m) = layers.mask {
            painter.image(
                m.id(),
                full,
                Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                Color32::WHITE,
            );
        }
    }
    if let Some(a) = layers.analysis {
        if settings.show_lines {
            for (i, l) in a.lines.iter().enumerate() {
                let c = a.families[i].map_or(Color32::GRAY, |f| FAMILY[f as usize]);
                painter.line_segment(
                    [screen(l.p0[0], l.p0[1]), screen(l.p1[0], l.p1[1])],
                    Stroke::new(2.5, c),
                );
            }
        }
        if settings.show_vanishing {
            vanishing_ui(&painter, a, rect, &screen);
        }
    }
    if let Some(m) = manual.as_deref() {
        draw_clicked(&painter, m, view, resp.hover_pos(), &screen);
    }
    let Some(cam) = &frame.camera else {
        return action;
    };
    draw_court_model(&painter, cam, settings, &screen);
    draw_balls(&painter, frame, s, &screen);
    draw_players(&painter, frame, cam, settings, &screen);
    draw_plan(plan, settings, |pts, stroke, dashed| {
        polyline(
            &painter,
            project_polyline(cam, pts, &screen),
            stroke,
            dashed,
        );
    });
    draw_robot(
        &painter,
        layers.robot,
        s * 20.0,
        |p| cam.project_ground(p).map(|q| screen(q.u, q.v)),
        |pts| project_polyline(cam, pts, &screen),
    );
    draw_people(
        &painter,
        layers.people,
        settings.radius_m,
        KEEP_OUT_SIGMAS,
        |p| cam.project_ground(p).map(|q| screen(q.u, q.v)),
        |pts| project_polyline(cam, pts, &screen),
    );
    action
}

/// A small court diagram for calibrating by clicking, upright like the court map: the far
/// baseline at the top, the camera's side at the bottom, left and right as seen from the
/// camera. The keypoint to click next is a large red ring, the clicked ones green, the rest grey.
pub fn keypoint_diagram_ui(ui: &mut egui::Ui, next: Option<CourtPoint>, clicked: &[ClickedPoint]) {
    let (rect, _) = ui.allocate_exact_size(Vec2::new(130.0, 236.0), Sense::hover());
    let painter = ui.painter_at(rect);
    let court_rect = Rect::from_min_max(
        rect.min + Vec2::new(14.0, 0.0),
        rect.max - Vec2::new(14.0, 18.0),
    );
    painter.rect_filled(court_rect, 2.0, Color32::from_rgb(30, 70, 120));
    // Court x (length) down, y (across) to the right: the map's orientation.
    let (hx, hy) = (
        court::HALF_LENGTH_M + 0.8,
        court::HALF_WIDTH_DOUBLES_M + 0.6,
    );
    let sc = (court_rect.width() / (2.0 * hy as f32)).min(court_rect.height() / (2.0 * hx as f32));
    let c = court_rect.center();
    let map = |p: CourtPoint| Pos2::new(c.x + p.y as f32 * sc, c.y + p.x as f32 * sc);
    for l in Court::default().lines() {
        let (a, b) = l.centre_segment();
        painter.line_segment([map(a), map(b)], Stroke::new(1.0, Color32::WHITE));
    }
    for k in Court::keypoints() {
        let done = clicked.iter().any(|c| c.name == k.name);
        let col = if done {
            Color32::from_rgb(0, 255, 120)
        } else {
            Color32::GRAY
        };
        painter.circle_filled(map(k.court_m), 2.5, col);
    }
    if let Some(n) = next {
        let red = Color32::from_rgb(255, 60, 60);
        painter.circle_filled(map(n), 3.5, red);
        painter.circle_stroke(map(n), 8.0, Stroke::new(2.5, red));
    }
    let small = egui::FontId::proportional(11.0);
    let grey = Color32::LIGHT_GRAY;
    painter.text(
        rect.left_center(),
        egui::Align2::LEFT_CENTER,
        "L",
        small.clone(),
        grey,
    );
    painter.text(
        rect.right_center(),
        egui::Align2::RIGHT_CENTER,
        "R",
        small.clone(),
        grey,
    );
    painter.text(
        rect.center_bottom(),
        egui::Align2::CENTER_BOTTOM,
        "camera",
        small,
        grey,
    );
}

/// The image view's input. The wheel zooms about the pointer (the image never leaves the
/// view); a double-click fits it. Outside calibration a drag pans. While calibrating by
/// clicking: a press on a clicked point drags that point (never pans, never adds one); a
/// click elsewhere adds the next keypoint once the double-click time has passed without a
/// second click, and only inside the image; the right or middle button, or Shift + drag,
/// pans.
fn view_input(
    ui: &egui::Ui,
    resp: &egui::Response,
    rect: Rect,
    (fit, image_px): (f32, Vec2),
    view: &mut ViewState,
    manual: Option<&mut ManualCalibration>,
) -> ImageAction {
    let mut action = ImageAction::None;
    let s = fit * view.zoom;
    let origin = rect.min + view.pan;
    let to_image = |p: Pos2| {
        [
            f64::from((p.x - origin.x) / s - 0.5),
            f64::from((p.y - origin.y) / s - 0.5),
        ]
    };
    let inside = |q: [f64; 2]| {
        (-0.5..=f64::from(image_px.x) - 0.5).contains(&q[0])
            && (-0.5..=f64::from(image_px.y) - 0.5).contains(&q[1])
    };
    let (now, pressed, down, origin_px, latest, mods) = ui.input(|i| {
        (
            i.time,
            i.pointer.primary_pressed(),
            i.pointer.primary_down(),
            i.pointer.press_origin(),
            i.pointer.latest_pos(),
            i.modifiers,
        )
    });
    let pan_key = mods.shift || mods.command;
    let calibrating = manual.is_some();
    if let Some(m) = manual {
        if pressed && resp.hovered() && !pan_key {
            if let Some(p) = origin_px.or(latest) {
                view.dragging = m.nearest(to_image(p), f64::from(12.0 / s));
                view.drag_moved = false;
            }
        }
        let mut released_point = false;
        if let Some(i) = view.dragging {
            if down {
                if let (Some(p), Some(o)) = (latest, origin_px) {
                    if !view.drag_moved && o.distance(p) > 0.5 {
                        m.begin_drag(i);
                        view.drag_moved = true;
                    }
                    if view.drag_moved {
                        let q = to_image(p);
                        let clamp = |v: f64, n: f32| v.clamp(-0.5, f64::from(n) - 0.5);
                        m.drag_to(i, [clamp(q[0], image_px.x), clamp(q[1], image_px.y)]);
                        action = ImageAction::Moved;
                    }
                }
            } else {
                released_point = true;
                if view.drag_moved {
                    action = ImageAction::Moved;
                }
                view.dragging = None;
            }
        }
        if resp.double_clicked() || resp.triple_clicked() {
            view.pending_click = None;
        } else if resp.clicked() && !released_point && !pan_key {
            view.pending_click = resp.interact_pointer_pos().map(|p| (p, now));
        }
        if let Some((p, t)) = view.pending_click {
            let wait = ui.ctx().options(|o| o.input_options.max_double_click_delay);
            if now - t > wait {
                view.pending_click = None;
                let q = to_image(p);
                action = if inside(q) {
                    ImageAction::Click(q)
                } else {
                    ImageAction::Outside
                };
            } else {
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_secs_f64(
                        wait - (now - t) + 0.01,
                    ));
            }
        }
    }
    let pan = if calibrating {
        resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
            || (resp.dragged_by(egui::PointerButton::Primary) && pan_key)
    } else {
        resp.dragged()
    };
    if pan && view.dragging.is_none() {
        view.pan += resp.drag_delta();
    }
    if resp.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            let old = view.zoom;
            view.zoom = (view.zoom * (scroll * 0.003).exp()).clamp(0.5, 20.0);
            if let Some(p) = resp.hover_pos() {
                // Keep the point under the pointer fixed.
                let rel = p - rect.min - view.pan;
                view.pan -= rel * (view.zoom / old - 1.0);
            }
        }
    }
    // At least 60 points of the image stay in view, whatever the pan and zoom.
    let shown = image_px * fit * view.zoom;
    let keep = Vec2::new(60.0_f32.min(shown.x), 60.0_f32.min(shown.y));
    view.pan.x = view.pan.x.clamp(keep.x - shown.x, rect.width() - keep.x);
    view.pan.y = view.pan.y.clamp(keep.y - shown.y, rect.height() - keep.y);
    if resp.double_clicked() || resp.triple_clicked() {
        action = ImageAction::Fit;
    }
    action
}

/// The clicked keypoints (numbered; the one being dragged in red) and, by the pointer, the
/// name of the next one to click.
fn draw_clicked(
    painter: &egui::Painter,
    m: &ManualCalibration,
    view: &ViewState,
    hover: Option<Pos2>,
    screen: &dyn Fn(f64, f64) -> Pos2,
) {
    for (i, p) in m.points.iter().enumerate() {
        let q = screen(p.pixel[0], p.pixel[1]);
        let col = if view.dragging == Some(i) {
            Color32::from_rgb(255, 80, 80)
        } else {
            Color32::from_rgb(0, 255, 120)
        };
        painter.circle_stroke(q, 7.0, Stroke::new(2.0, col));
        painter.line_segment(
            [q - Vec2::new(4.0, 0.0), q + Vec2::new(4.0, 0.0)],
            Stroke::new(1.0, col),
        );
        painter.line_segment(
            [q - Vec2::new(0.0, 4.0), q + Vec2::new(0.0, 4.0)],
            Stroke::new(1.0, col),
        );
        painter.text(
            q + Vec2::new(9.0, -9.0),
            egui::Align2::LEFT_BOTTOM,
            format!("{}", i + 1),
            egui::FontId::proportional(13.0),
            col,
        );
    }
    if let (Some(k), Some(hover)) = (m.next(), hover) {
        painter.text(
            hover + Vec2::new(14.0, 14.0),
            egui::Align2::LEFT_TOP,
            crate::calibration::manual::describe(k.name),
            egui::FontId::proportional(14.0),
            Color32::from_rgb(0, 255, 120),
        );
    }
}
/// The horizon and, through the fitted camera, the court model and its keypoints.
fn draw_court_model(
    painter: &egui::Painter,
    cam: &Camera,
    settings: &Settings,
    screen: &dyn Fn(f64, f64) -> Pos2,
) {
    if settings.show_vanishing {
        let hz = cam.horizon();
        if hz[1].abs() > 1e-9 {
            let (u0, u1) = (-1e4, f64::from(cam.width) + 1e4);
            let v = |u: f64| -(hz[0] * u + hz[2]) / hz[1];
            painter.line_segment(
                [screen(u0, v(u0)), screen(u1, v(u1))],
                Stroke::new(1.5, Color32::from_rgb(255, 0, 255)),
            );
        }
    }
    if settings.show_court_model {
        for l in Court::default().lines() {
            let (a, b) = l.centre_segment();
            painter.line(
                project_polyline(cam, &[a, b], screen),
                Stroke::new(1.5, LINES),
            );
        }
    }
    if settings.show_keypoints {
        for k in Court::keypoints() {
            if let Some(q) = cam.project_ground(k.court_m).filter(|q| cam.contains(*q)) {
                painter.circle_stroke(
                    screen(q.u, q.v),
                    4.0,
                    Stroke::new(1.5, Color32::from_rgb(0, 230, 255)),
                );
            }
        }
    }
}

/// Balls: the detected ones once the vision thread has run, else the truth file's.
fn draw_balls(painter: &egui::Painter, frame: &Frame, s: f32, screen: &dyn Fn(f64, f64) -> Pos2) {
    let balls: Vec<BallMark> = match &frame.detected_balls {
        Some(d) => d
            .iter()
            .map(|b| (b.pixel, b.radius_px, b.court_m, "ball"))
            .collect(),
        None => frame
            .truth
            .iter()
            .flat_map(|t| {
                t.balls
                    .iter()
                    .map(|b| (b.pixel, b.radius_px, Some(b.court_m), "ball (truth)"))
            })
            .collect(),
    };
    for (px, r, g, label) in balls {
        let p = screen(px[0], px[1]);
        painter.circle_stroke(
            p,
            (r as f32 * s).max(6.0),
            Stroke::new(2.0, Color32::YELLOW),
        );
        let text = match g {
            Some(g) => format!("{label} ({:.2}, {:.2}) m", g[0], g[1]),
            None => label.to_string(),
        };
        painter.text(
            p + Vec2::new(10.0, -10.0),
            egui::Align2::LEFT_BOTTOM,
            text,
            egui::FontId::proportional(14.0),
            Color32::YELLOW,
        );
    }
}

/// Players: the detected ones once the vision thread has run, else the truth file's, each with
/// its keep-out disc.
fn draw_players(
    painter: &egui::Painter,
    frame: &Frame,
    cam: &Camera,
    settings: &Settings,
    screen: &dyn Fn(f64, f64) -> Pos2,
) {
    let players: Vec<PlayerMark> = match &frame.detected_players {
        Some(d) => d
            .iter()
            .map(|p| (p.bbox_px, p.feet_court_m, "player"))
            .collect(),
        None => frame
            .truth
            .iter()
            .flat_map(|t| {
                t.players
                    .iter()
                    .map(|p| (p.bbox_px, Some(p.feet_court_m), "player (truth)"))
            })
            .collect(),
    };
    for (bb, feet, label) in players {
        painter.rect_stroke(
            Rect::from_min_max(screen(bb[0], bb[1]), screen(bb[0] + bb[2], bb[1] + bb[3])),
            0.0,
            Stroke::new(2.0, Color32::from_rgb(80, 160, 255)),
            egui::StrokeKind::Outside,
        );
        let text = match feet {
            Some(g) => format!("{label} ({:.2}, {:.2}) m", g[0], g[1]),
            None => label.to_string(),
        };
        painter.text(
            screen(bb[0], bb[1]) - Vec2::new(0.0, 4.0),
            egui::Align2::LEFT_BOTTOM,
            text,
            egui::FontId::proportional(14.0),
            Color32::from_rgb(80, 160, 255),
        );
        let Some(g) = feet else {
            continue;
        };
        let c = CourtPoint::new(g[0], g[1]);
        let disc = super::people::ground_circle(c, settings.radius_m);
        painter.line(
            project_polyline(cam, &disc, screen),
            Stroke::new(1.5, Color32::from_rgb(255, 120, 60)),
        );
    }
}

/// A player to draw: box, feet on the court (when placed), label.
type PlayerMark<'a> = ([f64; 4], Option<[f64; 2]>, &'a str);

/// Vanishing points: a ring when on screen, an arrow at the edge pointing towards it otherwise.
fn vanishing_ui(
    painter: &egui::Painter,
    a: &Analysis,
    rect: Rect,
    screen: &dyn Fn(f64, f64) -> Pos2,
) {
    for (f, vp) in a.vanishing_points.iter().enumerate() {
        let Some(vp) = vp else { continue };
        let p = screen(vp[0], vp[1]);
        if rect.shrink(10.0).contains(p) {
            painter.circle_stroke(p, 10.0, Stroke::new(2.5, FAMILY[f]));
        } else {
            let c = rect.center();
            let d = (p - c).normalized();
            let reach = ((rect.width() / 2.0 - 16.0) / d.x.abs().max(1e-6))
                .min((rect.height() / 2.0 - 16.0) / d.y.abs().max(1e-6));
            let tip = c + d * reach;
            painter.arrow(tip - d * 70.0, d * 70.0, Stroke::new(3.0, FAMILY[f]));
        }
    }
}

/// The plan: the GA's population (thin), its best (thick red), then the exact optimum dashed
/// on top, so that it shows even where it coincides with the plan. `line` draws a court-metre
/// polyline, dashed when asked.
pub(super) fn draw_plan(
    plan: &PlanView,
    settings: &Settings,
    mut line: impl FnMut(&[CourtPoint], Stroke, bool),
) {
    if let Some(r) = &plan.latest {
        if settings.show_population {
            for ind in r.population.iter().skip(1) {
                line(ind, Stroke::new(1.0, POP), false);
            }
        }
        if plan.plan.is_none() {
            line(&r.best_path, Stroke::new(3.0, BEST), false);
        }
    }
    if let Some(p) = &plan.plan {
        line(&p.path_m, Stroke::new(3.0, BEST), false);
        if settings.show_optimum {
            line(&p.optimal_path_m, Stroke::new(2.0, OPT), true);
        }
    }
}

/// A polyline on `painter`, dashed or solid.
pub(super) fn polyline(painter: &egui::Painter, pts: Vec<Pos2>, stroke: Stroke, dashed: bool) {
    if dashed {
        painter.extend(egui::Shape::dashed_line(&pts, stroke, 9.0, 6.0));
    } else {
        painter.line(pts, stroke);
    }
}
