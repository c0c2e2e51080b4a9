//! The Vision parameters and PID gains.

use super::*;

impl BallboyApp {
    /// HSV, Hough, ball and PID parameters; vision changes re-analyse the frame at once.
    pub(crate) fn parameters_ui(&mut self, ui: &mut egui::Ui) {
        let before = (self.settings.vision, self.settings.ball);
        egui::CollapsingHeader::new("Vision parameters").show(ui, |ui| {
            let m = &mut self.settings.vision.mask;
            ui.label("White-line mask (HSV, paper: S < 0.55, V > 0.78)");
            ui.add(egui::Slider::new(&mut m.s_max, 0.05..=1.0).text("S max"));
            ui.add(egui::Slider::new(&mut m.v_min, 0.3..=1.0).text("V min"));
            ui.add(egui::Slider::new(&mut m.contrast_min, 0.0..=0.3).text("contrast"));
            let l = &mut self.settings.vision.lines;
            ui.label("Hough lines");
            ui.add(egui::Slider::new(&mut l.theta_step_deg, 0.1..=2.0).text("θ step °"));
            ui.add(
                egui::Slider::new(&mut l.min_points_frac, 0.005..=0.1)
                    .text("min points (× diagonal)"),
            );
            ui.add(egui::Slider::new(&mut l.inlier_px, 0.5..=6.0).text("inlier px"));
            let b = &mut self.settings.ball;
            ui.label("Ball (HSV, paper: H 0.16–0.20, S > 0.85, V > 0.7)");
            ui.add(egui::Slider::new(&mut b.hue[0], 0.0..=0.5).text("H from"));
            ui.add(egui::Slider::new(&mut b.hue[1], 0.0..=0.5).text("H to"));
            ui.add(egui::Slider::new(&mut b.s_min, 0.0..=1.0).text("S min"));
            ui.add(egui::Slider::new(&mut b.v_min, 0.0..=1.0).text("V min"));
            if ui.button("Paper defaults").clicked() {
                self.settings.vision = CalibrationOptions::default();
                self.settings.ball = crate::vision::ball::BallOptions::default();
            }
        });
        if (self.settings.vision, self.settings.ball) != before {
            // Show the mask the new thresholds give.
            self.settings.show_mask |= self.settings.vision.mask != before.0.mask;
            self.commands.push(Command::Reanalyze);
        }
        egui::CollapsingHeader::new("PID follower").show(ui, |ui| {
            let f = &mut self.settings.follower;
            ui.add(egui::Slider::new(&mut f.kp, 0.0..=200.0).text("Kp (power/rad)"));
            ui.add(egui::Slider::new(&mut f.ki, 0.0..=20.0).text("Ki"));
            ui.add(egui::Slider::new(&mut f.kd, 0.0..=40.0).text("Kd"));
            ui.add(egui::Slider::new(&mut f.cruise_power, 10.0..=100.0).text("cruise power"));
            ui.label("Used by the next retrieval.");
            if ui.button("Defaults").clicked() {
                *f = crate::robot::drive::FollowerConfig::default();
            }
        });
    }
}
