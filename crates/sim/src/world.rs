//! The rapier2d world: every road user a kinematic body whose collider follows its outline,
//! and collision events between them.
//!
//! Rapier is used for what it is exact and fast at: broad and narrow phase. Bodies are
//! kinematic and placed at their planned poses each step, so the `CollisionPipeline` (collision
//! detection without dynamics) is the whole pipeline: contacts are those of the poses just
//! set, with no one-step lag and nothing integrated. Two traps of rapier 0.36 are avoided on
//! purpose: kinematic-kinematic pairs are switched on (they are ignored by default), and the
//! prediction distance is 0, so a collision starts when the outlines overlap, not when they
//! come within a margin.

use crate::outline::Outline;
use egolab_geom::{Pose2, Vec2};
use rapier2d_f64::prelude::*;
use std::sync::Mutex;

/// Two road users (indices: 0 the ego, then the objects in file order) whose outlines began to
/// overlap.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Contact {
    /// The smaller index.
    pub a: usize,
    /// The larger index.
    pub b: usize,
}

/// The world's bodies and rapier's collision state.
pub struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    islands: IslandManager,
    pipeline: CollisionPipeline,
    /// Each user's body, contact collider and lidar surface.
    users: Vec<(RigidBodyHandle, [ColliderHandle; 2])>,
    enabled: Vec<bool>,
}

/// Collects rapier's events during one step.
#[derive(Default)]
struct Started(Mutex<Vec<Contact>>);

impl EventHandler for Started {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        colliders: &ColliderSet,
        event: CollisionEvent,
        _pair: Option<&ContactPair>,
    ) {
        if let CollisionEvent::Started(h1, h2, _) = event {
            let user = |h| colliders.get(h).map(|c| c.user_data as usize);
            if let (Some(i), Some(j)) = (user(h1), user(h2)) {
                let mut started = self.0.lock().expect("not poisoned");
                started.push(Contact { a: i.min(j), b: i.max(j) });
            }
        }
    }

    fn handle_contact_force_event(
        &self,
        _: Real,
        _: &RigidBodySet,
        _: &ColliderSet,
        _: &ContactPair,
        _: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _: &SoftBodySet, _: &SoftBodyTearEvent) {}
}

fn iso(pose: Pose2) -> Pose {
    Pose::new(Vector::new(pose.position.x, pose.position.y), pose.theta)
}

impl World {
    /// A world with one body per outline, in order, all disabled until first placed.
    pub fn new(outlines: &[&Outline]) -> World {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let users = outlines
            .iter()
            .enumerate()
            .map(|(idx, outline)| {
                let body = bodies.insert(RigidBodyBuilder::kinematic_position_based().build());
                let parts = outline
                    .parts
                    .iter()
                    .filter_map(|part| {
                        let points = part.iter().map(|p| Vector::new(p.x, p.y)).collect();
                        SharedShape::convex_polyline(points).map(|shape| (Pose::IDENTITY, shape))
                    })
                    .collect();
                let collider = ColliderBuilder::compound(parts)
                    .active_collision_types(
                        ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_KINEMATIC,
                    )
                    .active_events(ActiveEvents::COLLISION_EVENTS)
                    .user_data(idx as u128)
                    .enabled(false)
                    .build();
                let collider = colliders.insert_with_parent(collider, body, &mut bodies);
                // What the lidar sees: the outline ring as a closed polyline, a sensor that
                // takes part in no contact. Parry casts rays at segments in closed form, where
                // the convex parts above go through GJK (slower, and about 0.1 mm short).
                let ring: Vec<Vector> =
                    outline.polygon.vertices().iter().map(|p| Vector::new(p.x, p.y)).collect();
                let n = ring.len() as u32;
                let segments = (0..n).map(|i| [i, (i + 1) % n]).collect();
                let surface = ColliderBuilder::polyline(ring, Some(segments))
                    .sensor(true)
                    .active_collision_types(ActiveCollisionTypes::empty())
                    .user_data(idx as u128)
                    .enabled(false)
                    .build();
                let surface = colliders.insert_with_parent(surface, body, &mut bodies);
                (body, [collider, surface])
            })
            .collect::<Vec<_>>();
        let enabled = vec![false; users.len()];
        World {
            bodies,
            colliders,
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            islands: IslandManager::new(),
            pipeline: CollisionPipeline::new(),
            users,
            enabled,
        }
    }

    /// The first outline (lidar surface) hit by the ray from `origin` along `direction` (a
    /// unit vector) within `max_range`, ignoring user `exclude` (the sensor's own body): the
    /// user, the distance and the cosine of the angle of incidence (1 head-on, 0 grazing).
    pub fn cast_ray(
        &self,
        origin: Vec2,
        direction: Vec2,
        max_range: f64,
        exclude: usize,
    ) -> Option<(usize, f64, f64)> {
        let filter = QueryFilter::new().exclude_solids().exclude_rigid_body(self.users[exclude].0);
        let query = self.broad_phase.as_query_pipeline(
            self.narrow_phase.query_dispatcher(),
            &self.bodies,
            &self.colliders,
            filter,
        );
        let ray = Ray::new(Vector::new(origin.x, origin.y), Vector::new(direction.x, direction.y));
        query.cast_ray_and_get_normal(&ray, max_range, true).and_then(|(handle, hit)| {
            let incidence = (hit.normal.x * direction.x + hit.normal.y * direction.y).abs();
            self.colliders
                .get(handle)
                .map(|c| (c.user_data as usize, hit.time_of_impact, incidence))
        })
    }

    /// Place every user (`None`: not in the world now) and return the contacts that began,
    /// sorted.
    pub fn step(&mut self, poses: &[Option<Pose2>]) -> Vec<Contact> {
        for (idx, pose) in poses.iter().enumerate() {
            let (body, handles) = self.users[idx];
            if let Some(pose) = pose {
                self.bodies[body].set_position(iso(*pose), true);
            }
            if self.enabled[idx] != pose.is_some() {
                self.enabled[idx] = pose.is_some();
                for handle in handles {
                    self.colliders[handle].set_enabled(pose.is_some());
                }
            }
        }
        let started = Started::default();
        self.pipeline.step(
            0.0,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &(),
            &started,
        );
        let mut contacts = started.0.into_inner().expect("not poisoned");
        contacts.sort_unstable();
        contacts.dedup();
        contacts
    }
}
