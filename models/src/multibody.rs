//! Problems of the IFToMM multibody benchmark library (González, Dopico, Lugrís and Cuadrado,
//! "A benchmarking system for MBS simulation software", Multibody Syst. Dyn. 16, 2006), as a user
//! writes them: positions and orientations, velocities by `.dot()`.

use lagrange_runtime::model;

model! {
    /// A02 of the benchmark library, the N-four-bar mechanism, at N = 4: nine uniform links of
    /// mass m and length l in a vertical plane (y up): five cranks on pivots l apart along the
    /// x axis, at angles `th0 … th4` from +x, and four couplers, at angles `ph1 … ph4`, each
    /// joining the free ends of neighbouring cranks. The four parallelograms move as one
    /// (one degree of freedom), but wherever the cranks lie horizontal every link is collinear:
    /// the eight loop-closure equations fall to rank four there and the mechanism could take
    /// four more motions. A simulation must pass these singular configurations on the
    /// parallelogram branch. (The library's case is N = 40; the singular passes are the same.)
    pub struct NFourBar;
    coordinates {
        /// Crank 0's angle from +x, rad.
        th0,
        /// Crank 1's angle from +x, rad.
        th1,
        /// Crank 2's angle from +x, rad.
        th2,
        /// Crank 3's angle from +x, rad.
        th3,
        /// Crank 4's angle from +x, rad.
        th4,
        /// Coupler 1's angle from +x, rad.
        ph1,
        /// Coupler 2's angle from +x, rad.
        ph2,
        /// Coupler 3's angle from +x, rad.
        ph3,
        /// Coupler 4's angle from +x, rad.
        ph4,
    }
    parameters {
        /// Mass of each link, kg.
        m,
        /// Length of each link, and the pivots' spacing, m.
        l,
        /// Gravitational acceleration, m/s².
        g,
    }
    /// A uniform rod's inertia about its centre, about the plane's normal (the other axes carry
    /// no motion).
    let rod = diag(0, 0, m * l.powi(2) / 12);
    let gravity = [0, -g, 0];
    /// Crank 0: its free end, and its centre.
    let tip0 = [l * cos(th0), l * sin(th0), 0];
    let crank0 = [l / 2 * cos(th0), l / 2 * sin(th0), 0];
    /// Crank 1: its free end, and its centre.
    let tip1 = [l + l * cos(th1), l * sin(th1), 0];
    let crank1 = [l + l / 2 * cos(th1), l / 2 * sin(th1), 0];
    /// Crank 2: its free end, and its centre.
    let tip2 = [2 * l + l * cos(th2), l * sin(th2), 0];
    let crank2 = [2 * l + l / 2 * cos(th2), l / 2 * sin(th2), 0];
    /// Crank 3: its free end, and its centre.
    let tip3 = [3 * l + l * cos(th3), l * sin(th3), 0];
    let crank3 = [3 * l + l / 2 * cos(th3), l / 2 * sin(th3), 0];
    /// Crank 4: its free end, and its centre.
    let tip4 = [4 * l + l * cos(th4), l * sin(th4), 0];
    let crank4 = [4 * l + l / 2 * cos(th4), l / 2 * sin(th4), 0];
    /// Coupler 1's centre, from crank 0's free end.
    let coupler1 = tip0 + l / 2 * [cos(ph1), sin(ph1), 0];
    /// Coupler 2's centre, from crank 1's free end.
    let coupler2 = tip1 + l / 2 * [cos(ph2), sin(ph2), 0];
    /// Coupler 3's centre, from crank 2's free end.
    let coupler3 = tip2 + l / 2 * [cos(ph3), sin(ph3), 0];
    /// Coupler 4's centre, from crank 3's free end.
    let coupler4 = tip3 + l / 2 * [cos(ph4), sin(ph4), 0];
    kinetic = body_kinetic(m, rod, crank0, rotation_z(th0))
        + body_kinetic(m, rod, crank1, rotation_z(th1))
        + body_kinetic(m, rod, crank2, rotation_z(th2))
        + body_kinetic(m, rod, crank3, rotation_z(th3))
        + body_kinetic(m, rod, crank4, rotation_z(th4))
        + body_kinetic(m, rod, coupler1, rotation_z(ph1))
        + body_kinetic(m, rod, coupler2, rotation_z(ph2))
        + body_kinetic(m, rod, coupler3, rotation_z(ph3))
        + body_kinetic(m, rod, coupler4, rotation_z(ph4));
    potential = uniform_gravity_potential(m, gravity, crank0)
        + uniform_gravity_potential(m, gravity, crank1)
        + uniform_gravity_potential(m, gravity, crank2)
        + uniform_gravity_potential(m, gravity, crank3)
        + uniform_gravity_potential(m, gravity, crank4)
        + uniform_gravity_potential(m, gravity, coupler1)
        + uniform_gravity_potential(m, gravity, coupler2)
        + uniform_gravity_potential(m, gravity, coupler3)
        + uniform_gravity_potential(m, gravity, coupler4);
    constraints {
        /// Coupler 1 reaches crank 1's free end: along x.
        close1_x: l * cos(th0) + l * cos(ph1) - (l + l * cos(th1)),
        /// … and along y.
        close1_y: l * sin(th0) + l * sin(ph1) - l * sin(th1),
        /// Coupler 2 reaches crank 2's free end: along x.
        close2_x: l + l * cos(th1) + l * cos(ph2) - (2 * l + l * cos(th2)),
        /// … and along y.
        close2_y: l * sin(th1) + l * sin(ph2) - l * sin(th2),
        /// Coupler 3 reaches crank 3's free end: along x.
        close3_x: 2 * l + l * cos(th2) + l * cos(ph3) - (3 * l + l * cos(th3)),
        /// … and along y.
        close3_y: l * sin(th2) + l * sin(ph3) - l * sin(th3),
        /// Coupler 4 reaches crank 4's free end: along x.
        close4_x: 3 * l + l * cos(th3) + l * cos(ph4) - (4 * l + l * cos(th4)),
        /// … and along y.
        close4_y: l * sin(th3) + l * sin(ph4) - l * sin(th4),
    }
    outputs {
        /// B0, crank 0's free end: the point the benchmark's reference solution follows, m.
        b0 = tip0,
    }
    // It moves through its singular configurations; it has no equilibrium worth declaring.
    operating_point { none }
}

model! {
    /// An overconstrained parallelogram, of the class of Bricard's mechanism (A04 of the library):
    /// three equal cranks of mass m and length l on pivots l apart along the x axis (y up), at
    /// angles `th1 … th3` from +x, carrying one coupler of mass mc and length 2l, at angle `ph`,
    /// pinned to the first crank's free end at its own end, to the second's at its centre and
    /// to the third's at its other end. Grübler's count gives no degree of freedom (four loop
    /// equations, four coordinates), yet it moves: one of the four rows always repeats the
    /// others (rank three), and a simulation must share the multipliers among them rather
    /// than refuse the model.
    pub struct OverconstrainedParallelogram;
    coordinates {
        /// First crank's angle from +x, rad.
        th1,
        /// Second crank's angle from +x, rad.
        th2,
        /// Third crank's angle from +x, rad.
        th3,
        /// The coupler's angle from +x, rad.
        ph,
    }
    parameters {
        /// Mass of each crank, kg.
        m,
        /// Mass of the coupler, kg.
        mc,
        /// Length of each crank, and the pivots' spacing, m.
        l,
        /// Gravitational acceleration, m/s².
        g,
    }
    /// The cranks' and the coupler's inertias about their centres, about the plane's normal.
    let rod = diag(0, 0, m * l.powi(2) / 12);
    let coupler_rod = diag(0, 0, mc * (2 * l).powi(2) / 12);
    let gravity = [0, -g, 0];
    /// The first crank's free end: the coupler's end.
    let tip1 = [l * cos(th1), l * sin(th1), 0];
    /// The coupler's direction.
    let along = [cos(ph), sin(ph), 0];
    kinetic = body_kinetic(m, rod, l / 2 * [cos(th1), sin(th1), 0], rotation_z(th1))
        + body_kinetic(m, rod, [l + l / 2 * cos(th2), l / 2 * sin(th2), 0], rotation_z(th2))
        + body_kinetic(m, rod, [2 * l + l / 2 * cos(th3), l / 2 * sin(th3), 0], rotation_z(th3))
        + body_kinetic(mc, coupler_rod, tip1 + l * along, rotation_z(ph));
    potential = g * (m * l / 2 * (sin(th1) + sin(th2) + sin(th3)) + mc * (l * sin(th1) + l * sin(ph)));
    constraints {
        /// The coupler's centre is on the second crank's free end: along x.
        centre_x: l * cos(th1) + l * cos(ph) - (l + l * cos(th2)),
        /// … and along y.
        centre_y: l * sin(th1) + l * sin(ph) - l * sin(th2),
        /// The coupler's far end is on the third crank's free end: along x.
        end_x: l * cos(th1) + 2 * l * cos(ph) - (2 * l + l * cos(th3)),
        /// … and along y.
        end_y: l * sin(th1) + 2 * l * sin(ph) - l * sin(th3),
    }
    operating_point { none }
}

model! {
    /// A04 of the benchmark library, Bricard's mechanism: five uniform rods of mass m, length l
    /// and square section c × c in a closed loop of six revolute joints, gravity along −y.
    /// At rest at the start, the rods run from the fixed pivot at the origin along +x, down
    /// −y, along +z, back along −x and up +y to the second fixed pivot at (0, 0, l); each
    /// joint's axis is perpendicular to both rods it joins (y, z, x, y, z, and x at the second
    /// pivot). Written as an open chain of five joint angles `q1 … q5` whose free end must
    /// reach the second pivot (three rows) with its joint's axis along x (two rows): Grübler's
    /// count gives no degree of freedom, yet Bricard's geometry leaves one, and the five rows
    /// have rank four wherever it moves. P3, the joint between the second and third rods, is
    /// the point the benchmark's reference follows.
    pub struct BricardMechanism;
    coordinates {
        /// The first rod's turn about y at the origin, rad.
        q1,
        /// The second rod's turn about the first's z axis, rad.
        q2,
        /// The third rod's turn about the second's x axis, rad.
        q3,
        /// The fourth rod's turn about the third's y axis, rad.
        q4,
        /// The fifth rod's turn about the fourth's z axis, rad.
        q5,
    }
    parameters {
        /// Mass of each rod, kg.
        m,
        /// Length of each rod, m.
        l,
        /// Side of each rod's square section, m.
        c,
        /// Gravitational acceleration, m/s².
        g,
    }
    /// A uniform bar's inertias about its centre: about its own axis, and across it.
    let along = m * 2 * c.powi(2) / 12;
    let across = m * (l.powi(2) + c.powi(2)) / 12;
    let gravity = [0, -g, 0];
    /// Each rod's orientation: the previous rod's, turned about the joint's axis.
    let r1 = rotation_y(q1);
    let r2 = r1 * rotation_z(q2);
    let r3 = r2 * rotation_x(q3);
    let r4 = r3 * rotation_y(q4);
    let r5 = r4 * rotation_z(q5);
    /// The joints along the chain: P1 between rods 1 and 2, P3 between 2 and 3, and so on.
    let p1 = r1 * [l, 0, 0];
    let p3 = p1 + r2 * [0, -l, 0];
    let p4 = p3 + r3 * [0, 0, l];
    let p5 = p4 + r4 * [-l, 0, 0];
    /// The fifth rod's free end, which the second fixed pivot holds.
    let p6 = p5 + r5 * [0, l, 0];
    let centre1 = r1 * [l / 2, 0, 0];
    let centre2 = p1 + r2 * [0, -l / 2, 0];
    let centre3 = p3 + r3 * [0, 0, l / 2];
    let centre4 = p4 + r4 * [-l / 2, 0, 0];
    let centre5 = p5 + r5 * [0, l / 2, 0];
    /// The fifth rod's x axis, which the second pivot's joint keeps along the reference x.
    let axis6 = r5 * [1, 0, 0];
    kinetic = body_kinetic(m, diag(along, across, across), centre1, r1)
        + body_kinetic(m, diag(across, along, across), centre2, r2)
        + body_kinetic(m, diag(across, across, along), centre3, r3)
        + body_kinetic(m, diag(along, across, across), centre4, r4)
        + body_kinetic(m, diag(across, along, across), centre5, r5);
    potential = uniform_gravity_potential(m, gravity, centre1)
        + uniform_gravity_potential(m, gravity, centre2)
        + uniform_gravity_potential(m, gravity, centre3)
        + uniform_gravity_potential(m, gravity, centre4)
        + uniform_gravity_potential(m, gravity, centre5);
    constraints {
        /// The fifth rod's end is on the second pivot: along x.
        pivot_x: dot(p6, [1, 0, 0]),
        /// … along y.
        pivot_y: dot(p6, [0, 1, 0]),
        /// … and along z.
        pivot_z: dot(p6, [0, 0, 1]) - l,
        /// The second pivot's axis, the fifth rod's x, has no y component …
        axis_y: dot(axis6, [0, 1, 0]),
        /// … and no z component.
        axis_z: dot(axis6, [0, 0, 1]),
    }
    outputs {
        /// P3, the joint between the second and third rods, m.
        p3 = p3,
    }
    operating_point { none }
}

model! {
    /// A05 of the benchmark library, the stiff flyball governor: a shaft turning freely about
    /// the vertical z axis (gravity along −z) carries two rods pinned at its top, a/2 either
    /// side of the axis at height h, each with a ball at its end, and a slider on the shaft at
    /// height s. The coupler rods that would join the slider to the rods' centres are
    /// spring–dampers of stiffness k, damping c and rest length d0, so every motion the
    /// couplers would forbid is a mode of rate k/c or c/m: stiff beside the balls' swing.
    /// The rods' angles `a1`, `a2` are measured down from the horizontal, outwards.
    pub struct FlyballGovernor;
    coordinates {
        /// The shaft's turn about the vertical, rad.
        phi,
        /// The slider's height on the shaft, m.
        s,
        /// The first rod's angle below the horizontal, on the shaft's +x side, rad.
        a1,
        /// The second rod's angle below the horizontal, on the −x side, rad.
        a2,
    }
    parameters {
        /// Mass of each ball, kg.
        mb,
        /// Mass of each rod, kg.
        mr,
        /// Mass of the slider, kg.
        ms,
        /// Length of each rod, from its pin to its ball, m.
        l,
        /// Height of the rods' pins, m.
        h,
        /// Spacing of the rods' pins, and of the couplers' anchors on the slider, m.
        a,
        /// A rod's moment of inertia across it, about its centre, kg m².
        rod_across,
        /// A rod's moment of inertia about its own axis, kg m².
        rod_along,
        /// The slider's moment of inertia about every axis of its centre, kg m².
        slider_inertia,
        /// The shaft's moment of inertia about its axis, kg m².
        shaft_inertia,
        /// Each coupler spring's stiffness, N/m.
        k,
        /// Each coupler damper's coefficient, N s/m.
        c,
        /// Each coupler's rest length, m.
        d0,
        /// Gravitational acceleration, m/s².
        g,
    }
    let gravity = [0, 0, -g];
    let shaft = rotation_z(phi);
    /// Each rod's axes: its own z along it, outwards and down, turned with the shaft.
    let rod1 = shaft * rotation_y(pi / 2 + a1);
    let rod2 = shaft * rotation_y(-pi / 2 - a2);
    let pin1 = shaft * [a / 2, 0, h];
    let pin2 = shaft * [-a / 2, 0, h];
    let ball1 = pin1 + rod1 * [0, 0, l];
    let ball2 = pin2 + rod2 * [0, 0, l];
    let centre1 = pin1 + rod1 * [0, 0, l / 2];
    let centre2 = pin2 + rod2 * [0, 0, l / 2];
    let slider = [0, 0, s];
    /// Each coupler's length, from its anchor on the slider to its rod's centre.
    let span1 = centre1 - (slider + shaft * [a / 2, 0, 0]);
    let span2 = centre2 - (slider + shaft * [-a / 2, 0, 0]);
    let d1 = sqrt(dot(span1, span1));
    let d2 = sqrt(dot(span2, span2));
    let rod = diag(rod_across, rod_across, rod_along);
    kinetic = shaft_inertia / 2 * phi.dot().powi(2)
        + body_kinetic(ms, diag(slider_inertia, slider_inertia, slider_inertia), slider, shaft)
        + body_kinetic(mr, rod, centre1, rod1)
        + body_kinetic(mr, rod, centre2, rod2)
        + point_kinetic(mb, ball1)
        + point_kinetic(mb, ball2);
    potential = k / 2 * ((d1 - d0).powi(2) + (d2 - d0).powi(2))
        + uniform_gravity_potential(ms, gravity, slider)
        + uniform_gravity_potential(mr, gravity, centre1)
        + uniform_gravity_potential(mr, gravity, centre2)
        + uniform_gravity_potential(mb, gravity, ball1)
        + uniform_gravity_potential(mb, gravity, ball2);
    dissipation = c / 2 * (d1.dot().powi(2) + d2.dot().powi(2));
    outputs {
        /// The first coupler's length, m.
        coupler1 = d1,
        /// The second coupler's length, m.
        coupler2 = d2,
        /// The power the dampers take from the motion, W.
        damping_power = c * (d1.dot().powi(2) + d2.dot().powi(2)),
    }
    operating_point { none }
}

impl FlyballGovernor {
    /// The benchmark library's governor (A05): a shaft and two rods of 1 m × 0.01 m × 0.01 m and
    /// a slider cube of 0.1 m, all of density 3000 kg/m³, the rods pinned 0.1 m apart at the
    /// shaft's top, balls of 5 kg at their ends, couplers of 8e5 N/m, 4e4 N s/m and 0.5 m at
    /// rest, g = 9.81 m/s².
    pub fn benchmark() -> FlyballGovernor {
        let (rod_mass, slider_mass) = (3000.0 * 1.0 * 0.01 * 0.01, 3000.0 * 0.1f64.powi(3));
        FlyballGovernor {
            mb: 5.0,
            mr: rod_mass,
            ms: slider_mass,
            l: 1.0,
            h: 1.0,
            a: 0.1,
            rod_across: rod_mass * (1.0 + 0.01f64.powi(2)) / 12.0,
            rod_along: rod_mass * 2.0 * 0.01f64.powi(2) / 12.0,
            slider_inertia: slider_mass * 2.0 * 0.1f64.powi(2) / 12.0,
            shaft_inertia: rod_mass * 2.0 * 0.01f64.powi(2) / 12.0,
            k: 8e5,
            c: 4e4,
            d0: 0.5,
            g: 9.81,
        }
    }
}
