//! The right panel's court map (metres, top-down) with its legend and the workers' status,
//! and the GA's cost plot.

use super::people::{draw_people, PeopleTrack};
use super::state::{age_words, Worker};
use super::view::{draw_plan, draw_robot, polyline, BEST, OPT, POP, ROBOT};
use super::{BallboyApp, Frame, PlanView, RobotTrack, Settings};
use crate::court::{self, Court, CourtPoint};
use crate::planning::post_discs;
use crate::robot::mission::KEEP_OUT_SIGMAS;
use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};

/// Side of the ground-error map's squares, metres.
const GROUND_CELL_M: f64 = 1.0;
/// The ground error the map's colour ramp ends at (red), metres.
const GROUND_RED_M: f64 = 0.30;

const KEEP_OUT: Color32 = Color32::from_rgb(255, 120, 60);
const PLAYER: Color32 = Color32::from_rgb(80, 160, 255);
const CAMERA: Color32 = Color32::from_rgb(255, 0, 255);

/// What the court map draws.
struct MapLayers<'a> {
    frame: Option<&'a Frame>,
    plan: &'a PlanView,
    robot: &'a RobotTrack,
    people: &'a PeopleTrack,
    settings: &'a Settings,
    start: CourtPoint,
    /// The calibration's expected ground error (1 σ, metres) on [`GROUND_CELL_M`] squares.
    ground_error: Option<&'a [(CourtPoint, f64)]>,
}

/// The map's colour for an expected ground error of `sigma_m`: green at 0, yellow at half of
/// [`GROUND_RED_M`], red from it on; the surer, the fainter (the court shows through).
fn error_colour(sigma_m: f64) -> Color32 {
    let t = (sigma_m / GROUND_RED_M).clamp(0.0, 1.0) as f32;
    let (r, g) = if t < 0.5 {
        (40.0 + 380.0 * t, 190.0 + 40.0 * t)
    } else {
        (230.0, 210.0 * (2.0 - 2.0 * t))
    };
    Color32::from_rgba_unmultiplied(r as u8, g as u8, 30, (70.0 + 130.0 * t) as u8)
}

/// Top-down map of the court in metres with the same objects, at most `max_height` tall.
fn court_map_ui(ui: &mut egui::Ui, layers: &MapLayers<'_>, max_height: f32) {
    let MapLayers {
        frame,
        plan,
        robot,
        people,
        settings,
        start,
        ground_error,
    } = *layers;
    let w = ui.available_width().min(max_height / 1.9);
    let size = Vec2::new(w, w * 1.9);
    let (rect, response) = ui.allocate_exact_size(size, Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, Color32::from_rgb(46, 112, 78));
    // x runs down the map (near baseline at the bottom), y to the right.
    let xm = court::HALF_LENGTH_M + court::RUNOFF_BEHIND_M;
    let ym = court::HALF_WIDTH_DOUBLES_M + court::RUNOFF_SIDE_M;
    let s = (rect.width() / (2.0 * ym as f32)).min(rect.height() / (2.0 * xm as f32));
    let c = rect.center();
    let map = |p: CourtPoint| Pos2::new(c.x + p.y as f32 * s, c.y + p.x as f32 * s);
    painter.rect_filled(
        Rect::from_two_pos(
            map(CourtPoint::new(
                -court::HALF_LENGTH_M,
                -court::HALF_WIDTH_DOUBLES_M,
            )),
            map(CourtPoint::new(
                court::HALF_LENGTH_M,
                court::HALF_WIDTH_DOUBLES_M,
            )),
        ),
        0.0,
        Color32::from_rgb(38, 88, 150),
    );
    if let Some(grid) = ground_error {
        let side = GROUND_CELL_M as f32 * s;
        for (g, sigma) in grid {
            painter.rect_filled(
                Rect::from_center_size(map(*g), Vec2::splat(side)),
                0.0,
                error_colour(*sigma),
            );
        }
        // The error where the pointer is.
        if let Some(pos) = response.hover_pos() {
            let here = CourtPoint::new(f64::from((pos.y - c.y) / s), f64::from((pos.x - c.x) / s));
            let half = GROUND_CELL_M / 2.0;
            if let Some((_, sigma)) = grid
                .iter()
                .find(|(g, _)| (g.x - here.x).abs() <= half && (g.y - here.y).abs() <= half)
            {
                response.on_hover_text(format!(
                    "({:.1}, {:.1}) m: expected ground error {:.0} cm (1 σ, the calibration's own)",
                    here.x,
                    here.y,
                    sigma * 100.0
                ));
            }
        }
    }
    for l in Court::default().lines() {
        let (a, b) = l.centre_segment();
        painter.line_segment([map(a), map(b)], Stroke::new(1.5, Color32::WHITE));
    }
    let [p0, p1] = post_discs();
    painter.line_segment(
        [map(p0.centre), map(p1.centre)],
        Stroke::new(2.0, Color32::from_gray(30)),
    );
    if let Some(f) = frame {
        for p in f.players() {
            painter.circle_stroke(
                map(p),
                settings.radius_m as f32 * s,
                Stroke::new(1.5, Color32::from_rgb(255, 120, 60)),
            );
            painter.circle_filled(map(p), 5.0, Color32::from_rgb(80, 160, 255));
        }
        for b in f.balls() {
            painter.circle_filled(map(b), 4.0, Color32::YELLOW);
        }
        if let Some(cam) = &f.camera {
            let cp = CourtPoint::new(cam.position_m[0], cam.position_m[1]);
            if rect.contains(map(cp)) {
                painter.circle_filled(map(cp), 5.0, Color32::from_rgb(255, 0, 255));
            }
        }
    }
    painter.rect_filled(
        Rect::from_center_size(map(start), Vec2::splat(8.0)),
        0.0,
        Color32::WHITE,
    );
    draw_plan(plan, settings, |pts, stroke, dashed| {
        polyline(
            &painter,
            pts.iter().map(|p| map(*p)).collect(),
            stroke,
            dashed,
        );
    });
    draw_robot(
        &painter,
        robot,
        s,
        |p| Some(map(p)),
        |pts| pts.iter().map(|p| map(*p)).collect(),
    );
    draw_people(
        &painter,
        people,
        settings.radius_m,
        KEEP_OUT_SIGMAS,
        |p| Some(map(p)),
        |pts| pts.iter().map(|p| map(*p)).collect(),
    );
}

/// What each mark on the map means.
const LEGEND: [(&str, Color32, Mark); 10] = [
    ("camera", CAMERA, Mark::Dot),
    ("robot start", Color32::WHITE, Mark::Square),
    ("ball", Color32::YELLOW, Mark::Dot),
    ("player", PLAYER, Mark::Dot),
    ("keep-out disc", KEEP_OUT, Mark::Ring),
    ("GA plan", BEST, Mark::Line),
    ("optimum (dashed)", OPT, Mark::Dashed),
    ("GA population", POP, Mark::Line),
    ("robot path", ROBOT, Mark::Line),
    ("ground error 0–30 cm", Color32::WHITE, Mark::Ramp),
];

#[derive(Clone, Copy)]
enum Mark {
    Dot,
    Square,
    Ring,
    Line,
    Dashed,
    Ramp,
}

/// The map's legend, two marks to a row.
pub fn legend_ui(ui: &mut egui::Ui) {
    egui::Grid::new("map-legend")
        .num_columns(2)
        .spacing([6.0, 2.0])
        .show(ui, |ui| {
            for (k, (name, col, mark)) in LEGEND.iter().enumerate() {
                ui.horizontal(|ui| {
                    let (r, _) = ui.allocate_exact_size(Vec2::new(18.0, 12.0), Sense::hover());
                    let p = ui.painter();
                    let c = r.center();
                    match mark {
                        Mark::Dot => {
                            p.circle_filled(c, 4.0, *col);
                        }
                        Mark::Square => {
                            p.rect_filled(Rect::from_center_size(c, Vec2::splat(7.0)), 0.0, *col);
                        }
                        Mark::Ring => {
                            p.circle_stroke(c, 5.0, Stroke::new(1.5, *col));
                        }
                        Mark::Line => {
                            p.line_segment(
                                [r.left_center(), r.right_center()],
                                Stroke::new(2.5, *col),
                            );
                        }
                        Mark::Ramp => {
                            for k in 0..6 {
                                let x = r.left() + 3.0 * k as f32;
                                p.rect_filled(
                                    Rect::from_min_size(
                                        Pos2::new(x, r.top()),
                                        Vec2::new(3.0, 12.0),
                                    ),
                                    0.0,
                                    error_colour(GROUND_RED_M * f64::from(k) / 5.0),
                                );
                            }
                        }
                        Mark::Dashed => {
                            p.extend(egui::Shape::dashed_line(
                                &[r.left_center(), r.right_center()],
                                Stroke::new(2.0, *col),
                                4.0,
                                3.0,
                            ));
                        }
                    }
                    ui.label(egui::RichText::new(*name).small());
                });
                if k % 2 == 1 {
                    ui.end_row();
                }
            }
        });
}

/// Best and mean cost per generation, with its axes named; the wheel and drags do not move it
/// (it always shows the whole run).
pub fn fitness_plot_ui(ui: &mut egui::Ui, plan: &PlanView, generations: usize) {
    use egui_plot::{Legend, Line, Plot, PlotPoints};
    let series = |k: usize| -> PlotPoints {
        plan.history
            .iter()
            .enumerate()
            .map(|(i, c)| [i as f64 + 1.0, c[k]])
            .collect()
    };
    ui.label(egui::RichText::new("GA cost per generation (cost = L + 20N + 30M)").small())
        .on_hover_text("the paper's cost of the best and of the mean individual: length L in metres plus 20 per point inside a keep-out disc (N) and 30 per segment crossing one (M)");
    Plot::new("fitness")
        .height(ui.available_height().max(60.0))
        .legend(Legend::default())
        .x_axis_label("generation")
        .include_x(0.0)
        .include_x(generations as f64)
        .include_y(0.0)
        .y_axis_label("cost")
        .allow_scroll(false)
        .allow_zoom(false)
        .allow_drag(false)
        .allow_boxed_zoom(false)
        .allow_double_click_reset(false)
        .show(ui, |p| {
            p.line(Line::new("best cost", series(0)));
            p.line(Line::new("mean cost", series(1)));
        });
}

impl BallboyApp {
    /// Where the plan starts: the robot when it is known (tracked during a retrieval, or in the
    /// scene's truth), else the start field.
    pub fn plan_start(&self) -> (CourtPoint, &'static str) {
        if let Some(p) = self.robot_track.tracked {
            return (CourtPoint::new(p.x_m, p.y_m), "the tracked robot");
        }
        if let Some(r) = self
            .frame
            .as_ref()
            .and_then(|f| f.truth.as_ref())
            .and_then(|t| t.robot.as_ref())
        {
            return (
                CourtPoint::new(r.position_m[0], r.position_m[1]),
                "the robot in the scene",
            );
        }
        (
            CourtPoint::new(self.settings.start_m[0], self.settings.start_m[1]),
            "the start field",
        )
    }

    /// The expected ground error of the current analysis's calibration, computed once per
    /// analysis (none for a camera set by hand, whose fit has no covariance here).
    fn refresh_ground_error(&mut self) {
        let Some(a) = self.analysis.as_ref().filter(|_| !self.camera_by_hand) else {
            self.ground_error = None;
            return;
        };
        if self
            .ground_error
            .as_ref()
            .is_some_and(|(b, _)| std::sync::Arc::ptr_eq(a, b))
        {
            return;
        }
        let grid = a
            .calibration
            .as_ref()
            .ok()
            .and_then(|c| {
                let cov = c.covariance?;
                Some(crate::calibration::uncertainty::ground_error_grid(
                    &cov,
                    &c.camera,
                    GROUND_CELL_M,
                ))
            })
            .unwrap_or_default();
        self.ground_error = Some((a.clone(), grid));
    }

    /// The right panel: the map, its legend and each worker's latest state with its age.
    pub(crate) fn map_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Court map (metres, top-down; camera side at the bottom)");
        let room = (ui.available_height() - 250.0).max(200.0);
        self.refresh_ground_error();
        let ground_error = self
            .ground_error
            .as_ref()
            .filter(|_| self.settings.show_ground_error)
            .map(|g| g.1.as_slice());
        let layers = MapLayers {
            frame: self.frame.as_ref(),
            plan: &self.plan,
            robot: &self.robot_track,
            people: &self.people,
            settings: &self.settings,
            start: self.plan_start().0,
            ground_error,
        };
        court_map_ui(ui, &layers, room);
        legend_ui(ui);
        ui.separator();
        egui::Grid::new("workers")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                for w in Worker::ALL {
                    ui.label(egui::RichText::new(w.name()).strong());
                    let text = match self.workers_seen.get(w) {
                        Some((t, age)) => format!("{} · {t}", age_words(age)),
                        None => "—".into(),
                    };
                    ui.add(egui::Label::new(egui::RichText::new(&text).small()).truncate())
                        .on_hover_text(text);
                    ui.end_row();
                }
            });
        // Ages tick: look again in a second.
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_secs(1));
    }
}
