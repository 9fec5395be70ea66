//! Mesh mass properties and mesh-geom poses against MuJoCo 4.0.1 on real Menagerie mesh files (the shared
//! `menagerie_models` folder): for each case, body mass, centre, principal inertia and frame and the geom's pose
//! (and fitted size) agree with what MuJoCo's compiler printed for the same XML (numbers generated with its
//! Python bindings; not this loader's output). Relative tolerance 1e-10 (observed: round-off). And, without
//! MuJoCo, the closed-form inertia of the sheared boxes of `tests/data/meshes_inertia` as MuJoCo 4.0.1's principal
//! axes iteration leaves it (stopped at 1e-7 of the tensor's largest element, whatever the mesh's size).

use super::{LoadOptions, load_file, load_str};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::path::Path;

struct Case {
    name: &'static str,
    dir: &'static str,
    file: &'static str,
    mesh_attrs: &'static str,
    geom_type: &'static str,
    geom_attrs: &'static str,
    compiler_attrs: &'static str,
    mass: f64,
    ipos: [f64; 3],
    iquat: [f64; 4],
    inertia: [f64; 3],
    geom_pos: [f64; 3],
    geom_quat: [f64; 4],
    geom_size: [f64; 3],
    mesh_pos: [f64; 3],
    mesh_quat: [f64; 4],
}

const CASES: &[Case] = &[
    Case {
        name: "legacy_stl",
        dir: "franka_emika_panda/assets",
        file: "link0.stl",
        mesh_attrs: r#""#,
        geom_type: "mesh",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 2.9964694374887095,
        ipos: [-0.029189764948128253, -0.0008794657433381035, 0.056603190871099385],
        iquat: [
            0.0041174421928277805,
            0.5649162892407873,
            0.013287536949858625,
            0.8250309534690312,
        ],
        inertia: [0.012606349358678671, 0.011691926253041308, 0.008516744289339155],
        geom_pos: [-0.029189764948128253, -0.0008794657433381035, 0.056603190871099385],
        geom_quat: [
            0.0041174421928277805,
            0.5649162892407873,
            0.013287536949858625,
            0.8250309534690312,
        ],
        geom_size: [0.08795145720673056, 0.09678180273799966, 0.13696475672838504],
        mesh_pos: [-0.029189764948128253, -0.0008794657433381035, 0.056603190871099385],
        mesh_quat: [
            0.0041174421928277805,
            0.5649162892407873,
            0.013287536949858625,
            0.8250309534690312,
        ],
    },
    Case {
        name: "legacy_obj",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#""#,
        geom_type: "mesh",
        geom_attrs: r#"pos="0.1 0.2 0.3" euler="10 20 30""#,
        compiler_attrs: r#""#,
        mass: 2.2942685795081292,
        ipos: [0.09214983476525311, 0.18429182157985605, 0.22710941856284605],
        iquat: [
            0.9021539100975956,
            0.3050935563545355,
            0.19344086227356563,
            0.23583230730631624,
        ],
        inertia: [0.015101501807852797, 0.014898481218539322, 0.0036174523972585296],
        geom_pos: [0.09214983476525311, 0.18429182157985605, 0.22710941856284605],
        geom_quat: [
            0.9021539100975956,
            0.3050935563545355,
            0.19344086227356563,
            0.23583230730631624,
        ],
        geom_size: [0.055027913025515976, 0.07550334215635858, 0.14811397639859422],
        mesh_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        mesh_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
    },
    Case {
        name: "legacy_obj_mass",
        dir: "franka_emika_panda/assets",
        file: "finger_0.obj",
        mesh_attrs: r#""#,
        geom_type: "mesh",
        geom_attrs: r#"mass="0.3""#,
        compiler_attrs: r#""#,
        mass: 0.3,
        ipos: [4.874233902204576e-07, 0.015695411594453968, 0.01687440937109482],
        iquat: [
            0.7064136178036908,
            0.02719047154582849,
            -0.02698282842741521,
            0.7067619159297385,
        ],
        inertia: [6.560216145741809e-05, 6.394343594542588e-05, 1.6095508972509935e-05],
        geom_pos: [4.874233902204576e-07, 0.015695411594453968, 0.01687440937109482],
        geom_quat: [
            0.7064136178036908,
            0.02719047154582849,
            -0.02698282842741521,
            0.7067619159297385,
        ],
        geom_size: [0.0144094324512693, 0.01050261853475005, 0.037334465025340866],
        mesh_pos: [4.874233902204576e-07, 0.015695411594453968, 0.01687440937109482],
        mesh_quat: [
            0.7064136178036908,
            0.02719047154582849,
            -0.02698282842741521,
            0.7067619159297385,
        ],
    },
    Case {
        name: "exact_obj",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#"inertia="exact""#,
        geom_type: "mesh",
        geom_attrs: r#"density="500""#,
        compiler_attrs: r#""#,
        mass: 1.146625671679046,
        ipos: [2.8339557234862958e-09, -0.03249579312599894, -0.06758175455732213],
        iquat: [
            0.9816830320290335,
            0.19052145186673583,
            6.5788851091898174e-06,
            -3.1009567758871175e-05,
        ],
        inertia: [0.007550025767758925, 0.007448707429182155, 0.0018082070586522014],
        geom_pos: [2.8339557234862958e-09, -0.03249579312599894, -0.06758175455732213],
        geom_quat: [
            0.9816830320290335,
            0.19052145186673583,
            6.5788851091898174e-06,
            -3.1009567758871175e-05,
        ],
        geom_size: [0.055015231846153236, 0.07552193996150824, 0.1481152194928158],
        mesh_pos: [2.8339557234862958e-09, -0.03249579312599894, -0.06758175455732213],
        mesh_quat: [
            0.9816830320290335,
            0.19052145186673583,
            6.5788851091898174e-06,
            -3.1009567758871175e-05,
        ],
    },
    Case {
        name: "shell_obj",
        dir: "franka_emika_panda/assets",
        file: "finger_0.obj",
        mesh_attrs: r#"inertia="shell""#,
        geom_type: "mesh",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 4.683284325728904,
        ipos: [-4.449033107053259e-07, 0.015717264300571302, 0.01909494981156782],
        iquat: [
            0.7066088415829475,
            0.033136924823956235,
            -0.03312508578334851,
            0.7060514272359091,
        ],
        inertia: [0.0014328456608701191, 0.0013628114821480856, 0.0003702631045276864],
        geom_pos: [-4.449033107053259e-07, 0.015717264300571302, 0.01909494981156782],
        geom_quat: [
            0.7066088415829475,
            0.033136924823956235,
            -0.03312508578334851,
            0.7060514272359091,
        ],
        geom_size: [0.014918450246997584, 0.01050324575887033, 0.03517196568712582],
        mesh_pos: [-4.449033107053259e-07, 0.015717264300571302, 0.01909494981156782],
        mesh_quat: [
            0.7066088415829475,
            0.033136924823956235,
            -0.03312508578334851,
            0.7060514272359091,
        ],
    },
    Case {
        name: "scaled_stl",
        dir: "aloha/assets",
        file: "vx300s_2_shoulder.stl",
        mesh_attrs: r#"scale="0.001 0.001 0.001""#,
        geom_type: "mesh",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 0.33253523116749,
        ipos: [7.750435013387897e-11, -0.0006325719563753529, 0.023391457864014132],
        iquat: [0.0, 0.7071067811865489, 0.0, 0.7071067811865489],
        inertia: [0.0003587512274223492, 0.0003411950584527969, 0.0002479502092220484],
        geom_pos: [7.750435013387897e-11, -0.0006325719563753529, 0.023391457864014132],
        geom_quat: [0.0, 0.7071067811865489, 0.0, 0.7071067811865489],
        geom_size: [0.04110854213598604, 0.06148204443766786, 0.06149999992249589],
        mesh_pos: [7.750435013387897e-11, -0.0006325719563753529, 0.023391457864014132],
        mesh_quat: [0.0, 0.7071067811865489, 0.0, 0.7071067811865489],
    },
    Case {
        name: "ref_mirror",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#"refpos="0.01 0.02 0.03" refquat="0.9 0.1 0.2 0.3" scale="1 -1 1""#,
        geom_type: "mesh",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 2.2942685795081292,
        ipos: [-0.008488143092460612, 0.0669825488663533, -0.08841030060229182],
        iquat: [
            0.9259600647437537,
            -0.0752488113261332,
            -0.26006628051942093,
            0.26325102968562414,
        ],
        inertia: [0.015101501807852772, 0.014898481218539296, 0.0036174523972585704],
        geom_pos: [-0.008488143092460612, 0.0669825488663533, -0.08841030060229182],
        geom_quat: [
            0.9259600647437537,
            -0.0752488113261332,
            -0.26006628051942093,
            0.26325102968562414,
        ],
        geom_size: [0.055027913025545674, 0.07550334250732688, 0.14811397651795716],
        mesh_pos: [-0.008488143092460612, 0.0669825488663533, -0.08841030060229182],
        mesh_quat: [
            0.9259600647437537,
            -0.0752488113261332,
            -0.26006628051942093,
            0.26325102968562414,
        ],
    },
    Case {
        name: "fit_box",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#""#,
        geom_type: "box",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 2.481055637310479,
        ipos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        iquat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        inertia: [0.01633098518930173, 0.016111435751147332, 0.003911965993469153],
        geom_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        geom_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        geom_size: [0.04724792308066922, 0.04997836764806236, 0.1313353773805383],
        mesh_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        mesh_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
    },
    Case {
        name: "fit_capsule",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#""#,
        geom_type: "capsule",
        geom_attrs: r#"fitscale="1.5""#,
        compiler_attrs: r#""#,
        mass: 6.987806801914152,
        ipos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        iquat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        inertia: [0.11278656900886291, 0.11278656900886291, 0.01771447937512012],
        geom_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        geom_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        geom_size: [0.07291971804654869, 0.1605432070475331, 0.0],
        mesh_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        mesh_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
    },
    Case {
        name: "fit_cylinder",
        dir: "franka_emika_panda/assets",
        file: "link2.obj",
        mesh_attrs: r#""#,
        geom_type: "cylinder",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 1.9659924578870387,
        ipos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        iquat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
        inertia: [0.012638422813427481, 0.012638422813427481, 0.0023242521570294565],
        geom_pos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        geom_quat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
        geom_size: [0.04862568086727892, 0.1323337404542007, 0.0],
        mesh_pos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        mesh_quat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
    },
    Case {
        name: "fit_sphere",
        dir: "franka_emika_panda/assets",
        file: "link2.obj",
        mesh_attrs: r#""#,
        geom_type: "sphere",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 1.8773962876706816,
        ipos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        iquat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
        inertia: [0.004398056892989761, 0.004398056892989761, 0.004398056892989761],
        geom_pos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        geom_quat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
        geom_size: [0.07652836739625285, 0.0, 0.0],
        mesh_pos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        mesh_quat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
    },
    Case {
        name: "fit_ellipsoid",
        dir: "franka_emika_panda/assets",
        file: "link2.obj",
        mesh_attrs: r#""#,
        geom_type: "ellipsoid",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 1.3096129211885124,
        ipos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        iquat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
        inertia: [0.005241682101891487, 0.005171609495351566, 0.0012396003567863175],
        geom_pos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        geom_quat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
        geom_size: [0.04725021556669824, 0.0500011461678596, 0.1323337404542007],
        mesh_pos: [3.082555797250514e-06, -0.06860275289482917, 0.032209729783899625],
        mesh_quat: [
            0.560722894612833,
            0.8280034980672496,
            -0.00016462604728088262,
            0.00012467425873582738,
        ],
    },
    Case {
        name: "aabb_box",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#""#,
        geom_type: "box",
        geom_attrs: r#""#,
        compiler_attrs: r#"fitaabb="true""#,
        mass: 4.478263397143694,
        ipos: [-8.977972314778512e-06, -0.026733802575873072, -0.07306662044054646],
        iquat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        inertia: [0.037411545176213916, 0.0341419720844901, 0.012305759327208872],
        geom_pos: [-8.977972314778512e-06, -0.026733802575873072, -0.07306662044054646],
        geom_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        geom_size: [0.05501528906384506, 0.07222864619890415, 0.1408726786931126],
        mesh_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        mesh_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
    },
    Case {
        name: "aabb_capsule",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#""#,
        geom_type: "capsule",
        geom_attrs: r#""#,
        compiler_attrs: r#"fitaabb="true""#,
        mass: 3.8284987546762888,
        ipos: [-8.977972314778512e-06, -0.026733802575873072, -0.07306662044054646],
        iquat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        inertia: [0.02306940962724074, 0.02306940962724074, 0.00916314797966964],
        geom_pos: [-8.977972314778512e-06, -0.026733802575873072, -0.07306662044054646],
        geom_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        geom_size: [0.07222864619890415, 0.06864403249420845, 0.0],
        mesh_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        mesh_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
    },
    Case {
        name: "aabb_cylinder",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#""#,
        geom_type: "cylinder",
        geom_attrs: r#""#,
        compiler_attrs: r#"fitaabb="true""#,
        mass: 4.617698684842042,
        ipos: [-8.977972314778512e-06, -0.026733802575873072, -0.07306662044054646],
        iquat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        inertia: [0.03656885592285686, 0.03656885592285686, 0.012045214681782034],
        geom_pos: [-8.977972314778512e-06, -0.026733802575873072, -0.07306662044054646],
        geom_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
        geom_size: [0.07222864619890415, 0.1408726786931126, 0.0],
        mesh_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        mesh_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
    },
    Case {
        name: "legacy_link0_0",
        dir: "franka_emika_panda/assets",
        file: "link0_0.obj",
        mesh_attrs: r#""#,
        geom_type: "mesh",
        geom_attrs: r#""#,
        compiler_attrs: r#""#,
        mass: 0.002690539184564254,
        ipos: [-0.02434170828822727, 0.06898584110227565, 0.03700129727856048],
        iquat: [
            0.5862113216174127,
            0.27670772354026346,
            0.3244006891591831,
            0.6888783020343876,
        ],
        inertia: [7.32728928670005e-08, 5.786282077576264e-08, 5.783209868066882e-08],
        geom_pos: [-0.02434170828822727, 0.06898584110227565, 0.03700129727856048],
        geom_quat: [
            0.5862113216174127,
            0.27670772354026346,
            0.3244006891591831,
            0.6888783020343876,
        ],
        geom_size: [0.006725125877165719, 0.00889445248886066, 0.009065880497036868],
        mesh_pos: [-0.02434170828822727, 0.06898584110227565, 0.03700129727856048],
        mesh_quat: [
            0.5862113216174127,
            0.27670772354026346,
            0.3244006891591831,
            0.6888783020343876,
        ],
    },
    Case {
        name: "aabb_sphere",
        dir: "franka_emika_panda/assets",
        file: "link1.obj",
        mesh_attrs: r#""#,
        geom_type: "sphere",
        geom_attrs: r#"euler="0 90 0""#,
        compiler_attrs: r#"fitaabb="true""#,
        mass: 11.710324442547298,
        ipos: [-0.07306662044054646, -0.026733802575873072, 8.977972314762288e-06],
        iquat: [
            0.6941325098504797,
            0.13457244599230206,
            0.6941790953615021,
            -0.13485436259687467,
        ],
        inertia: [0.0929570781840019, 0.0929570781840019, 0.0929570781840019],
        geom_pos: [-0.07306662044054646, -0.026733802575873072, 8.977972314762288e-06],
        geom_quat: [
            0.6941325098504797,
            0.13457244599230206,
            0.6941790953615021,
            -0.13485436259687467,
        ],
        geom_size: [0.1408726786931126, 0.0, 0.0],
        mesh_pos: [2.241522543390092e-06, -0.03247938590237313, -0.06757587078328016],
        mesh_quat: [
            0.9816845504453734,
            0.19051352338685681,
            3.2940930749054726e-05,
            -0.00019934514282237797,
        ],
    },
];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn near(a: &[f64], b: &[f64], tol: f64, what: &str, case: &str) {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol * scale, "{case}: {what}: {a:?} vs MuJoCo {b:?}");
    }
}

fn quat_near(q: &UnitQuaternion<f64>, b: &[f64; 4], tol: f64, what: &str, case: &str) {
    let a = [q.w, q.i, q.j, q.k];
    let same = (0..4).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
    let flip = (0..4).map(|k| (a[k] + b[k]).abs()).fold(0.0, f64::max);
    assert!(same.min(flip) <= tol, "{case}: {what}: {a:?} vs MuJoCo {b:?}");
}

pub(crate) fn assets() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/menagerie_models")
}

#[test]
fn mesh_inertia_and_geom_pose_match_mujoco() {
    let root = assets();
    if !root.is_dir() {
        panic!("the shared Menagerie assets are missing: {}", root.display());
    }
    for c in CASES {
        let xml = format!(
            r#"<mujoco><compiler meshdir="{}/{}" {}/>
<asset><mesh name="m" file="{}" {}/></asset>
<worldbody><body><joint/><geom type="{}" mesh="m" {}/></body></worldbody></mujoco>"#,
            root.display(),
            c.dir,
            c.compiler_attrs,
            c.file,
            c.mesh_attrs,
            c.geom_type,
            c.geom_attrs
        );
        let m = match load_str(&xml, c.name, Path::new("."), &LoadOptions::default()) {
            Ok(l) => l.model,
            Err(e) => panic!("{}: {e}", c.name),
        };
        let b = &m.bodies[1].inertial;
        let tol = 1e-10;
        assert!(
            rel(b.mass_kg, c.mass) <= tol,
            "{}: mass {} vs MuJoCo {}",
            c.name,
            b.mass_kg,
            c.mass
        );
        near(b.com_body.as_slice(), &c.ipos, tol, "ipos", c.name);
        near(b.principal_inertia_kg_m2.as_slice(), &c.inertia, tol, "inertia", c.name);
        // The body's principal frame: compare the tensors (eigenvector signs are a convention).
        let t = |q: &UnitQuaternion<f64>, d: &[f64]| {
            let r = q.to_rotation_matrix().into_inner();
            r * Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])) * r.transpose()
        };
        let mj = UnitQuaternion::from_quaternion(Quaternion::new(c.iquat[0], c.iquat[1], c.iquat[2], c.iquat[3]));
        near(
            t(&b.principal_quat_body, b.principal_inertia_kg_m2.as_slice()).as_slice(),
            t(&mj, &c.inertia).as_slice(),
            tol,
            "inertia tensor",
            c.name,
        );
        let g = &m.geoms[0];
        near(g.pos_body.as_slice(), &c.geom_pos, tol, "geom_pos", c.name);
        quat_near(&g.quat_body, &c.geom_quat, 1e-10, "geom_quat", c.name);
        if c.geom_type != "mesh" {
            near(&g.size, &c.geom_size, tol, "geom_size", c.name);
        } else {
            let mesh = &m.meshes[0];
            assert!(mesh.read, "{}", c.name);
            near(mesh.frame_pos.as_slice(), &c.mesh_pos, tol, "mesh_pos", c.name);
            quat_near(&mesh.frame_quat, &c.mesh_quat, 1e-10, "mesh_quat", c.name);
        }
    }
}

/// The sheared box of `tests/data/meshes_inertia/make_meshes.py` (`[-a, a] × [-b, b] × [-c, c]`, x moved by ±d on
/// the y = ±b faces: x' = x + (d / b) y) at unit density: its volume and inertia tensor about its centre (which is
/// the origin), in closed form.
fn sheared_box(a: f64, b: f64, c: f64, d: f64) -> (f64, Matrix3<f64>) {
    let v = 8.0 * a * b * c;
    // ∫x'², ∫y², ∫z², ∫x'y.
    let (xx, yy, zz, xy) = (
        v * (a * a + d * d) / 3.0,
        v * b * b / 3.0,
        v * c * c / 3.0,
        v * d * b / 3.0,
    );
    (v, Matrix3::new(yy + zz, -xy, 0.0, -xy, xx + zz, 0.0, 0.0, 0.0, xx + yy))
}

fn row_major(m: &Matrix3<f64>) -> [f64; 9] {
    [
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)],
    ]
}

/// R diag(ev) Rᵀ for MuJoCo's (w, x, y, z) quaternion.
fn from_principal(ev: &[f64; 3], q: &[f64; 4]) -> Matrix3<f64> {
    let r = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
        .to_rotation_matrix()
        .into_inner();
    r * Matrix3::from_diagonal(&Vector3::from(*ev)) * r.transpose()
}

#[test]
fn mesh_principal_axes_stop_at_mujocos_relative_tolerance_at_any_scale() {
    use super::meshinertia::{MESH_EIG_RELTOL, eig3};
    let keeps = sheared_box(1.0, 0.75, 0.5, 2f64.powi(-23)).1;
    let turns = sheared_box(1.0, 0.75, 0.5, 2f64.powi(-10)).1;
    // |Ixy| is 5.7e-8 of the largest element: no rotation, the diagonal is the answer (sorted descending by
    // quarter turns) and Ixy is dropped.
    let (ev1, q1) = eig3(&row_major(&keeps), MESH_EIG_RELTOL);
    assert_eq!(ev1, [keeps[(2, 2)], keeps[(1, 1)], keeps[(0, 0)]]);
    let mut diag = keeps;
    diag[(0, 1)] = 0.0;
    diag[(1, 0)] = 0.0;
    near(
        from_principal(&ev1, &q1).as_slice(),
        diag.as_slice(),
        1e-15,
        "kept axes",
        "2^-23",
    );
    // |Ixy| 4.7e-4: diagonalised.
    let (ev2, q2) = eig3(&row_major(&turns), MESH_EIG_RELTOL);
    near(
        from_principal(&ev2, &q2).as_slice(),
        turns.as_slice(),
        1e-15,
        "diagonalised",
        "2^-10",
    );
    // The same at any size (powers of two scale exactly): a 4 mm link's unit-density inertia is ~1e-10, a 30 m
    // body's ~1e7. An absolute stopping threshold (2e-15) left the small tensor undiagonalised and turned the large
    // one's axes.
    for k in [2f64.powi(-40), 2f64.powi(-20), 2f64.powi(20)] {
        let (ev, q) = eig3(&row_major(&(keeps * k)), MESH_EIG_RELTOL);
        assert_eq!((ev, q), (ev1.map(|x| x * k), q1), "2^-23 × {k:e}");
        let (ev, q) = eig3(&row_major(&(turns * k)), MESH_EIG_RELTOL);
        assert_eq!((ev, q), (ev2.map(|x| x * k), q2), "2^-10 × {k:e}");
    }
}

#[test]
fn visual_mesh_inertia_of_sheared_boxes_is_mujocos_closed_form() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/meshes_inertia/mesh_inertia.xml");
    let m = match load_file(&path, &LoadOptions::default()) {
        Ok(l) => l.model,
        Err(e) => panic!("{e}"),
    };
    let density = 1000.0;
    // (body, mesh scale, a, b, c, d, MuJoCo keeps the file's axes)
    let cases = [
        ("keeps_axes", 2f64.powi(-5), 1.0, 0.75, 0.5, 2f64.powi(-23), true),
        ("tiny", 2f64.powi(-8), 1.0, 0.75, 0.5, 2f64.powi(-10), false),
        ("tiny_mm", 1e-3, 1.0, 0.75, 0.5, 2f64.powi(-10), false),
        (
            "near_square",
            1e-2,
            1.0 - 2f64.powi(-23),
            1.0,
            0.5,
            2f64.powi(-22),
            false,
        ),
    ];
    for (name, s, a, b, c, d, keeps_axes) in cases {
        let (v, t) = sheared_box(a, b, c, d);
        let mut t = t * density * s.powi(5);
        if keeps_axes {
            t[(0, 1)] = 0.0;
            t[(1, 0)] = 0.0;
        }
        let Some(body) = m.bodies.iter().find(|x| x.name == name) else {
            panic!("no body {name}")
        };
        let inr = &body.inertial;
        assert!(
            rel(inr.mass_kg, density * v * s.powi(3)) <= 1e-14,
            "{name}: mass {}",
            inr.mass_kg
        );
        assert!(inr.com_body.norm() <= 1e-15 * s, "{name}: centre {:?}", inr.com_body);
        let r = inr.principal_quat_body.to_rotation_matrix().into_inner();
        let ours = r * Matrix3::from_diagonal(&inr.principal_inertia_kg_m2) * r.transpose();
        near(ours.as_slice(), t.as_slice(), 1e-13, "inertia tensor", name);
        if keeps_axes {
            // The principal axes are the file's (permuted).
            assert!(
                r.iter().all(|x| x.abs() < 1e-15 || (x.abs() - 1.0).abs() < 1e-15),
                "{name}: {r}"
            );
        }
    }
}
