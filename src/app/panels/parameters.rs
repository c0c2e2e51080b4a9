//! The Vision parameters and PID gains.

use super::*;

impl BallboyApp {
    /// HSV, Hough, ball and PID parameters; vision changes re-analyse the frame at once.
    pub(crate) fn parameters_ui(&mut self, ui: &mut egui::Ui) {
        let before = (self.settings.vision, self.settings.ball);
        egui::CollapsingHeader::new("Vision parameters").show(ui, |ui| {
            let m = &mut self.settings.vision.mask;
            ui.label("White-line mask (HSV, paper: S < 0.55, V > 0.78)");
            ui.add(egui::Slider::new(&mut m.s_max, 0.05..=1.0).step_by(0.01).text("S max"))
                .on_hover_text("largest saturation of line paint (paper: 0.55)");
            ui.add(egui::Slider::new(&mut m.v_min, 0.3..=1.0).step_by(0.01).text("V min"))
                .on_hover_text("smallest brightness of line paint (paper: 0.78)");
            ui.add(egui::Slider::new(&mut m.contrast_min, 0.0..=0.3).step_by(0.005).text("contrast"))
                .on_hover_text("how much brighter than the ground beside it a line pixel must be (ballboy's addition; 0: off)");
            let l = &mut self.settings.vision.lines;
            ui.label("Hough lines");
            ui.add(egui::Slider::new(&mut l.theta_step_deg, 0.1..=2.0).step_by(0.05).text("θ step °"))
                .on_hover_text("the Hough accumulator's angle step, degrees");
            ui.add(
                egui::Slider::new(&mut l.min_points_frac, 0.005..=0.1)
                    .step_by(0.001)
                    .text("min votes"),
            )
            .on_hover_text("fewest mask pixels on a line, as a fraction of the image diagonal");
            ui.add(egui::Slider::new(&mut l.inlier_px, 0.5..=6.0).step_by(0.1).text("inlier px"))
                .on_hover_text("how far from a line a pixel may lie and still count for it, pixels");
            let b = &mut self.settings.ball;
            ui.label("Ball (HSV, paper: H 0.16–0.20, S > 0.85, V > 0.7)");
            ui.add(egui::Slider::new(&mut b.hue[0], 0.0..=0.5).step_by(0.005).text("H from"))
                .on_hover_text("lowest hue of the ball, 0–1 (paper: 0.16)");
            ui.add(egui::Slider::new(&mut b.hue[1], 0.0..=0.5).step_by(0.005).text("H to"))
                .on_hover_text("highest hue of the ball, 0–1 (paper: 0.20)");
            ui.add(egui::Slider::new(&mut b.s_min, 0.0..=1.0).step_by(0.01).text("S min"))
                .on_hover_text("lowest saturation of the ball (paper: 0.85)");
            ui.add(egui::Slider::new(&mut b.v_min, 0.0..=1.0).step_by(0.01).text("V min"))
                .on_hover_text("lowest brightness of the ball (paper: 0.7)");
            if ui
                .button("Paper defaults")
                .on_hover_text("every vision threshold back to the paper's value")
                .clicked()
            {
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
            ui.add(
                egui::Slider::new(&mut f.kp, 0.0..=200.0)
                    .step_by(0.5)
                    .text("Kp"),
            )
            .on_hover_text("proportional gain: motor power per radian of heading error");
            ui.add(
                egui::Slider::new(&mut f.ki, 0.0..=20.0)
                    .step_by(0.1)
                    .text("Ki"),
            )
            .on_hover_text("integral gain: power per radian-second");
            ui.add(
                egui::Slider::new(&mut f.kd, 0.0..=40.0)
                    .step_by(0.1)
                    .text("Kd"),
            )
            .on_hover_text("derivative gain: power per radian per second");
            ui.add(
                egui::Slider::new(&mut f.cruise_power, 10.0..=100.0)
                    .step_by(1.0)
                    .text("cruise"),
            )
            .on_hover_text("wheel power on straight going, percent of the EV3's full power");
            ui.label("Used by the next retrieval.");
            if ui
                .button("Defaults")
                .on_hover_text("the gains ballboy ships with")
                .clicked()
            {
                *f = crate::robot::drive::FollowerConfig::default();
            }
        });
    }
}
