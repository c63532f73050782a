//! The top-down view: the robot at its pose, the cup at p_bs, the object
//! on the robot's x axis out to the person's hand, the hand's force as an
//! arrow, and the path so far. The view follows the robot.
//!
//! In the simulator the object's end can be dragged: the drag becomes a
//! spring force on the object (`POST /api/sim/hand`), released at zero.

use egui::{Color32, Pos2, Sense, Shape, Stroke, Ui, Vec2, vec2};

use crate::api::HandForce;
use crate::state::Dashboard;

/// Cup position along the body x axis (m), DESIGN §4 p_bs.
const CUP_X_M: f64 = 0.33;
/// Lever from the cup to the person's end of the object (m), DESIGN §7.
const LEVER_M: f64 = 0.6;
/// Go1 body footprint (m).
const BODY_M: (f64, f64) = (0.65, 0.28);
/// Metres shown across the view.
const SPAN_M: f64 = 4.0;
/// Arrow length per newton (m/N).
const ARROW_M_PER_N: f64 = 0.02;
/// Drag spring: newtons per point (screen pixel) of drag, whatever the
/// view's size, and the largest force sent. Gentle on purpose: the cup
/// lets go at about 4 N sideways (DESIGN §7), 40 points of drag here.
pub const DRAG_N_PER_POINT: f64 = 0.1;
/// The largest drag force (N).
pub const DRAG_MAX_N: f64 = 30.0;

/// World ↔ screen for one frame, centred on the robot.
struct Frame {
    centre: Pos2,
    origin: [f64; 2],
    px_per_m: f32,
}

impl Frame {
    fn to_screen(&self, p: [f64; 2]) -> Pos2 {
        let dx = (p[0] - self.origin[0]) as f32;
        let dy = (p[1] - self.origin[1]) as f32;
        // World y points left of x: screen y grows downward.
        self.centre + vec2(dx, -dy) * self.px_per_m
    }

    fn to_world(&self, p: Pos2) -> [f64; 2] {
        let d = (p - self.centre) / self.px_per_m;
        [
            self.origin[0] + f64::from(d.x),
            self.origin[1] - f64::from(d.y),
        ]
    }
}

fn body_to_world(pose: [f64; 3], b: [f64; 2]) -> [f64; 2] {
    let (sin, cos) = pose[2].sin_cos();
    [
        pose[0] + cos * b[0] - sin * b[1],
        pose[1] + sin * b[0] + cos * b[1],
    ]
}

/// Draws the view in a square as wide as the space given.
pub fn topdown_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.heading("Top-down");
    let side = ui.available_width().min(ui.available_height()).max(120.0);
    let (response, painter) = ui.allocate_painter(Vec2::splat(side), Sense::drag());
    s.probe.rect("topdown", response.rect);
    let rect = response.rect;
    painter.rect_filled(rect, 4.0, Color32::from_gray(24));
    // The robot's own pose (the backend's), not the controller's integral.
    let shown = s.shown_record().copied();
    let pose = shown.as_ref().map_or([0.0; 3], |r| r.robot_pose);
    let frame = Frame {
        centre: rect.center(),
        origin: [pose[0], pose[1]],
        px_per_m: side / SPAN_M as f32,
    };
    grid(&painter, &frame, rect);
    let path: Vec<Pos2> = s
        .shown_path()
        .points()
        .map(|p| frame.to_screen(*p))
        .collect();
    painter.add(Shape::line(
        path,
        Stroke::new(1.5, Color32::from_rgb(90, 140, 200)),
    ));
    robot(&painter, &frame, pose);

    let cup = body_to_world(pose, [CUP_X_M, 0.0]);
    let end = body_to_world(pose, [CUP_X_M + LEVER_M, 0.0]);
    let detached = shown.as_ref().is_some_and(|r| r.detached);
    let object_colour = if detached {
        Color32::from_gray(90)
    } else {
        Color32::from_rgb(200, 160, 90)
    };
    painter.line_segment(
        [frame.to_screen(cup), frame.to_screen(end)],
        Stroke::new(5.0, object_colour),
    );
    painter.circle_filled(frame.to_screen(cup), 5.0, Color32::from_rgb(240, 240, 240));
    // The person holds the object's far end.
    let hand = end;
    painter.circle_filled(frame.to_screen(hand), 7.0, Color32::from_rgb(250, 200, 170));
    if let Some(r) = &shown {
        // u_h is in the body frame; draw it at the hand in the world frame.
        let f = body_to_world([0.0, 0.0, pose[2]], [r.u_h[0], r.u_h[1]]);
        let tip = [
            hand[0] + f[0] * ARROW_M_PER_N,
            hand[1] + f[1] * ARROW_M_PER_N,
        ];
        let (a, b) = (frame.to_screen(hand), frame.to_screen(tip));
        painter.arrow(a, b - a, Stroke::new(2.5, Color32::from_rgb(255, 90, 90)));
    }
    drag(s, &response, &frame, &painter, end, pose);
}

fn grid(painter: &egui::Painter, frame: &Frame, rect: egui::Rect) {
    let stroke = Stroke::new(1.0, Color32::from_gray(44));
    let lo = frame.to_world(rect.left_bottom());
    let hi = frame.to_world(rect.right_top());
    let step = 0.5;
    let mut x = (lo[0] / step).floor() * step;
    while x <= hi[0] {
        let a = frame.to_screen([x, lo[1]]);
        painter.vline(a.x, rect.y_range(), stroke);
        x += step;
    }
    let mut y = (lo[1] / step).floor() * step;
    while y <= hi[1] {
        let a = frame.to_screen([lo[0], y]);
        painter.hline(rect.x_range(), a.y, stroke);
        y += step;
    }
}

fn robot(painter: &egui::Painter, frame: &Frame, pose: [f64; 3]) {
    let (l, w) = (BODY_M.0 / 2.0, BODY_M.1 / 2.0);
    let corners =
        [[l, w], [-l, w], [-l, -w], [l, -w]].map(|c| frame.to_screen(body_to_world(pose, c)));
    painter.add(Shape::convex_polygon(
        corners.to_vec(),
        Color32::from_rgb(70, 80, 95),
        Stroke::new(1.5, Color32::from_rgb(160, 170, 190)),
    ));
    let nose = frame.to_screen(body_to_world(pose, [l, 0.0]));
    let centre = frame.to_screen(body_to_world(pose, [0.0, 0.0]));
    painter.line_segment(
        [centre, nose],
        Stroke::new(2.0, Color32::from_rgb(160, 170, 190)),
    );
}

fn drag(
    s: &mut Dashboard,
    response: &egui::Response,
    frame: &Frame,
    painter: &egui::Painter,
    end: [f64; 2],
    pose: [f64; 3],
) {
    if !s.is_sim() || !s.is_live() || s.review.is_some() {
        s.drag.force = None;
        return;
    }
    let end_px = frame.to_screen(end);
    let grab = response.dragged()
        && response
            .interact_pointer_pos()
            .is_some_and(|p| s.drag.force.is_some() || p.distance(end_px) < 24.0);
    if grab && let Some(p) = response.interact_pointer_pos() {
        let w = frame.to_world(p);
        let n_per_m = DRAG_N_PER_POINT * f64::from(frame.px_per_m);
        let mut f = [(w[0] - end[0]) * n_per_m, (w[1] - end[1]) * n_per_m];
        let norm = f[0].hypot(f[1]);
        if norm > DRAG_MAX_N {
            f = [f[0] * DRAG_MAX_N / norm, f[1] * DRAG_MAX_N / norm];
        }
        // The API takes the body frame, like u_h.
        let b = body_to_world([0.0, 0.0, -pose[2]], f);
        let force = HandForce {
            fx: b[0],
            fy: b[1],
            tau: 0.0,
        };
        painter.line_segment(
            [end_px, p],
            Stroke::new(1.5, Color32::from_rgb(255, 220, 120)),
        );
        // The transport posts it at a fixed rate (model::hold); the
        // app renews it every frame while the drag lasts.
        s.drag.force = Some(force);
    } else {
        s.drag.force = None;
    }
    let hint = match s.drag.force {
        Some(f) => format!(
            "pull {:+.1} N, side {:+.1} N, moment {:+.2} N·m",
            f.fx,
            f.fy,
            f.fy * LEVER_M
        ),
        None => "drag the object's end to pull (0.1 N per point)".to_owned(),
    };
    s.probe.value("hand", hint.clone());
    painter.text(
        response.rect.left_bottom() + vec2(6.0, -6.0),
        egui::Align2::LEFT_BOTTOM,
        hint,
        egui::FontId::proportional(11.0),
        Color32::from_gray(150),
    );
}
