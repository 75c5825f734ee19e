//! The pusher can only push: how the pusher's measured motion becomes the body's.
//!
//! A servo on whole encoder counts moves the tip in steps (a revolute count is about
//! 0.1 mm at the tip), so over one physics step the tip may move slightly backwards along
//! the pushed normal while its motion over a few steps pushes. While the net motion since
//! the pusher last pushed points out of the body, the body stays where it is
//! (quasi-static: no push, no motion) and the displacement is carried on; once the net
//! motion pushes again the world moves the body by it. A net back-off beyond the slack
//! along the normal is the body leaving the pusher: contact lost — except while the axes
//! are `holding` (stopping, when the two axes do not stop in step): the body is left
//! where it is and the gap is closed before the next push moves it.

use super::{SlidingBody, SlidingWorld, WorldError};
use crate::geometry::Vec2;

/// The pusher's motion not yet passed to the world.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NetPush {
    moved: Vec2,
    since: f64,
}

impl NetPush {
    /// A pusher that has just captured the body with its tip `moved` past the contact
    /// over the last `since` seconds: the next step passes that on.
    pub fn carrying(moved: Vec2, since: f64) -> Self {
        Self { moved, since }
    }

    /// The tip moved by `displacement` over `dt` (s): move `world` by the net push, if
    /// there is one. `slack_mm`: how far the pusher may back off before contact is lost.
    pub fn step<B: SlidingBody>(
        &mut self,
        world: &mut SlidingWorld<B>,
        displacement: Vec2,
        dt: f64,
        holding: bool,
        slack_mm: f64,
    ) -> Result<(), WorldError> {
        let moved = self.moved + displacement;
        let since = self.since + dt;
        match world.step(moved / since, since) {
            Ok(_) => {
                *self = Self::default();
                Ok(())
            }
            Err(WorldError::ContactLost(into)) => {
                let normal = world
                    .pose
                    .direction_to_world(world.body.push_normal_local());
                if !holding && -normal.dot(&moved) > slack_mm {
                    return Err(WorldError::ContactLost(into));
                }
                *self = Self { moved, since };
                Ok(())
            }
            Err(e) => Err(e),
        }
    }
}
