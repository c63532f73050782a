//! The robot's path for the top-down view: poses kept only when the robot
//! has moved a little, in a bounded queue, so drawing it stays cheap however
//! long the run.

use std::collections::VecDeque;

/// A bounded trail of world positions (m).
#[derive(Debug, Clone)]
pub struct Path {
    points: VecDeque<[f64; 2]>,
    max_points: usize,
    min_step_m: f64,
}

impl Default for Path {
    fn default() -> Self {
        Self::new(4096, 0.01)
    }
}

impl Path {
    /// Keeps at most `max_points`, each at least `min_step_m` from the last.
    #[must_use]
    pub fn new(max_points: usize, min_step_m: f64) -> Self {
        Self {
            points: VecDeque::with_capacity(max_points),
            max_points: max_points.max(2),
            min_step_m,
        }
    }

    /// Offers a position; kept if far enough from the previous one.
    pub fn offer(&mut self, xy: [f64; 2]) {
        if let Some(last) = self.points.back() {
            let (dx, dy) = (xy[0] - last[0], xy[1] - last[1]);
            if dx.hypot(dy) < self.min_step_m {
                return;
            }
        }
        if self.points.len() == self.max_points {
            self.points.pop_front();
        }
        self.points.push_back(xy);
    }

    /// The kept points, oldest first.
    pub fn points(&self) -> impl Iterator<Item = &[f64; 2]> {
        self.points.iter()
    }

    /// How many points are kept.
    #[must_use]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the path is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Forgets the path.
    pub fn clear(&mut self) {
        self.points.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_only_moves_and_stays_bounded() {
        let mut p = Path::new(3, 0.1);
        p.offer([0.0, 0.0]);
        p.offer([0.05, 0.0]);
        assert_eq!(p.len(), 1, "too close to keep");
        for i in 1..10 {
            p.offer([f64::from(i), 0.0]);
        }
        assert_eq!(p.len(), 3);
        assert_eq!(p.points().next(), Some(&[7.0, 0.0]));
    }
}
