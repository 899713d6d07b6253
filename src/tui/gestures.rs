//! Built-in demo gestures: activation patterns whose static equilibria serve as targets until the
//! controller issue brings the thesis's vowel targets. They are gestures, not vowels.
pub struct Gesture {
    pub name: &'static str,
    pub act: &'static str,
}

pub const GESTURES: [Gesture; 5] = [
    Gesture {
        name: "front raise (i-like)",
        act: "GGp=0.3,MH=0.2",
    },
    Gesture {
        name: "low back (a-like)",
        act: "HG=0.3,JO=0.3",
    },
    Gesture {
        name: "back raise (u-like)",
        act: "SG=0.3,GGp=0.1",
    },
    Gesture {
        name: "tip up",
        act: "SLa=0.4,SLp=0.2",
    },
    Gesture {
        name: "jaw open",
        act: "JO=0.4",
    },
];
