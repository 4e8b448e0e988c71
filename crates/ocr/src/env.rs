//! Sequence labelling as degenerate imitation: the state is (the word's images, the position,
//! the previously predicted letter); the expert's action is the true letter; the policy reads the
//! word greedily left to right.

use std::sync::Arc;

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Split,
};

use crate::data::{Letters, LETTERS, PIXELS};

/// Which words play which part in one fold of the protocol.
#[derive(Clone, Debug)]
pub struct OcrEnv {
    data: Arc<Letters>,
    train: Vec<usize>,
    validation: Vec<usize>,
    test: Vec<usize>,
    /// Whether the features include the previously predicted letter (all but `none`).
    pub structured: bool,
}

/// Everything that changes while a word is read.
#[derive(Clone, Debug)]
pub struct OcrState {
    word: usize,
    position: usize,
    previous: Option<u8>,
    correct: u32,
}

impl OcrEnv {
    /// Fold `test_fold` is the test set; the other folds train. Validation (DAgger's choice of
    /// policy) reads every fourth training word again: the protocol has no other held-out data.
    pub fn fold(data: Arc<Letters>, test_fold: u8, structured: bool) -> OcrEnv {
        let (test, train): (Vec<usize>, Vec<usize>) =
            (0..data.words.len()).partition(|&w| data.words[w].fold == test_fold);
        OcrEnv {
            // Every fourth training word: enough to rank DAgger's policies, a quarter of the cost.
            validation: train.iter().copied().step_by(4).collect(),
            data,
            train,
            test,
            structured,
        }
    }

    /// The words of `split`, as indices into the data.
    pub fn words(&self, split: Split) -> &[usize] {
        match split {
            Split::Train => &self.train,
            Split::Validation => &self.validation,
            Split::Test => &self.test,
        }
    }

    /// Letters in the words of `split`.
    pub fn letters_in(&self, split: Split) -> usize {
        self.words(split)
            .iter()
            .map(|&w| self.data.words[w].letters.len())
            .sum()
    }

    /// Index of the "previous letter is `c`" feature.
    pub fn previous_feature(c: u8) -> u32 {
        PIXELS as u32 + u32::from(c)
    }
}

impl Env for OcrEnv {
    type State = OcrState;

    fn feature_space(&self) -> FeatureSpace {
        let dim = if self.structured {
            PIXELS + LETTERS as usize
        } else {
            PIXELS
        };
        FeatureSpace::SparseBinary { dim }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Classes(LETTERS)
    }

    fn metric_name(&self) -> &'static str {
        "char_accuracy"
    }

    fn higher_is_better(&self) -> bool {
        true
    }

    fn split_size(&self, split: Split) -> Option<usize> {
        Some(self.words(split).len())
    }

    fn reset(&self, episode: &EpisodeSpec) -> OcrState {
        let word = self.words(episode.split)[episode.index as usize];
        OcrState {
            word,
            position: 0,
            previous: None,
            correct: 0,
        }
    }

    fn observe(&self, state: &OcrState, features: &mut Features) {
        let Features::Sparse(set) = features else {
            unreachable!("OCR features are sparse")
        };
        set.clear();
        let image = self.data.words[state.word].images[state.position];
        set.extend((0..PIXELS as u32).filter(|&p| image >> p & 1 == 1));
        if let (true, Some(c)) = (self.structured, state.previous) {
            set.push(Self::previous_feature(c));
        }
    }

    fn step(&self, state: &mut OcrState, action: Action) -> Progress {
        let word = &self.data.words[state.word];
        let predicted = action
            .as_class()
            .filter(|&c| c < LETTERS)
            .unwrap_or_else(|| panic!("OCR takes one of {LETTERS} letters, not {action:?}"))
            as u8;
        state.correct += u32::from(predicted == word.letters[state.position]);
        state.previous = Some(predicted);
        state.position += 1;
        if state.position == word.letters.len() {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    fn metric(&self, state: &OcrState) -> EpisodeMetric {
        let len = self.data.words[state.word].letters.len() as f64;
        EpisodeMetric {
            value: f64::from(state.correct) / len,
            weight: len,
        }
    }
}

/// The expert of sequence labelling: the true letter.
pub struct TrueLabel;

impl Expert<OcrEnv> for TrueLabel {
    fn act(&self, env: &OcrEnv, state: &OcrState, _: &mut imitation::seed::Rng) -> Action {
        Action::Class(u32::from(
            env.data.words[state.word].letters[state.position],
        ))
    }
}
