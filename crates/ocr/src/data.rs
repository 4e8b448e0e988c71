//! Loading Taskar's OCR letters (`letter.data`, optionally gzipped) into words.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// Pixels of a letter image: 16 rows x 8 columns.
pub const PIXELS: usize = 128;
/// Letters of the alphabet: the classes.
pub const LETTERS: u32 = 26;
/// The data set's number of folds.
pub const FOLDS: u8 = 10;

/// One handwritten word.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Word {
    /// The cross-validation fold, 0 to 9.
    pub fold: u8,
    /// Letters as 0..26 (`a` is 0).
    pub letters: Vec<u8>,
    /// Each letter's image; bit `r * 8 + c` is the pixel at row `r`, column `c`.
    pub images: Vec<u128>,
}

/// All words of the data set, in file order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Letters {
    /// Every word, in file order.
    pub words: Vec<Word>,
}

/// A line of the file that is not what the format says.
#[derive(Debug, thiserror::Error)]
pub enum OcrDataError {
    #[error("{path}: cannot read")]
    /// The file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// The reason.
        source: std::io::Error,
    },
    #[error("{path}, line {line}: {problem}")]
    /// A line does not follow the format.
    Format {
        /// The file.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    #[error("{path}: {problem}")]
    /// The file is not one this reader takes (not a regular file, too large).
    Refused {
        /// The file.
        path: PathBuf,
        /// Which limit it broke.
        problem: String,
    },
    #[error("{path}: no letters in the file")]
    /// The file holds no letters.
    Empty {
        /// The file.
        path: PathBuf,
    },
}

const FIELDS: [&str; 6] = ["id", "letter", "next_id", "word_id", "position", "fold"];

struct Row {
    id: i64,
    letter: u8,
    next_id: i64,
    word_id: i64,
    position: i64,
    fold: u8,
    image: u128,
}

fn parse_row(text: &str) -> Result<Row, String> {
    let cells: Vec<&str> = text.trim_end_matches(['\t', '\r']).split('\t').collect();
    if cells.len() != 6 + PIXELS {
        return Err(format!(
            "{} tab-separated columns, expected {} (6 fields and 128 pixels)",
            cells.len(),
            6 + PIXELS
        ));
    }
    let int = |k: usize| -> Result<i64, String> {
        cells[k].trim().parse::<i64>().map_err(|_| {
            format!(
                "field `{}` (column {}) is `{}`, not an integer",
                FIELDS[k],
                k + 1,
                cells[k]
            )
        })
    };
    let letter = match cells[1].trim().as_bytes() {
        [c @ b'a'..=b'z'] => c - b'a',
        _ => {
            return Err(format!(
                "field `letter` (column 2) is `{}`, expected one of a-z",
                cells[1]
            ))
        }
    };
    let fold = int(5)?;
    if !(0..i64::from(FOLDS)).contains(&fold) {
        return Err(format!("field `fold` (column 6) is {fold}, expected 0-9"));
    }
    let mut image = 0u128;
    for (p, cell) in cells[6..].iter().enumerate() {
        match cell.trim() {
            "0" => {}
            "1" => image |= 1 << p,
            other => {
                return Err(format!(
                    "pixel p_{}_{} (column {}) is `{other}`, expected 0 or 1",
                    p / 8,
                    p % 8,
                    p + 7
                ))
            }
        }
    }
    Ok(Row {
        id: int(0)?,
        letter,
        next_id: int(2)?,
        word_id: int(3)?,
        position: int(4)?,
        fold: fold as u8,
        image,
    })
}

/// The longest line read (a letter's line is about 300 bytes).
pub const MAX_LINE_BYTES: u64 = 64 << 10;

/// The most text read from one file, after decompression (Taskar's letters are 15 MB).
pub const MAX_TEXT_BYTES: u64 = 1 << 30;

/// Reads `letter.data` or `letter.data.gz` (gzip is recognised by its magic bytes).
pub fn load(path: &Path) -> Result<Letters, OcrDataError> {
    let io = |source| OcrDataError::Io {
        path: path.to_path_buf(),
        source,
    };
    imitation::files::check_regular(path, imitation::files::MAX_INPUT_BYTES).map_err(
        |problem| OcrDataError::Refused {
            path: path.to_path_buf(),
            problem,
        },
    )?;
    let mut file = std::fs::File::open(path).map_err(io)?;
    let mut magic = [0u8; 2];
    let gz = file.read(&mut magic).map_err(io)? == 2 && magic == [0x1f, 0x8b];
    let file = std::fs::File::open(path).map_err(io)?;
    let reader: Box<dyn BufRead> = if gz {
        Box::new(BufReader::new(flate2::read::MultiGzDecoder::new(file)))
    } else {
        Box::new(BufReader::new(file))
    };
    parse(reader, path)
}

/// Parses the text of the format; `path` is only for messages.
pub fn parse(reader: impl BufRead, path: &Path) -> Result<Letters, OcrDataError> {
    let format = |line: usize, problem: String| OcrDataError::Format {
        path: path.to_path_buf(),
        line,
        problem,
    };
    let mut words: Vec<Word> = Vec::new();
    // The previous row's (id, next_id, word_id, position, fold), while its word is unfinished.
    let mut open: Option<(i64, i64, i64, i64, u8)> = None;
    let mut last_line = 0;
    let mut reader = reader;
    let mut total: u64 = 0;
    for line in 1.. {
        // Lines and the whole text are bounded, so that a line of gigabytes (a gzip bomb)
        // is refused, not allocated.
        let mut bytes = Vec::new();
        let read = (&mut reader)
            .take(MAX_LINE_BYTES + 1)
            .read_until(b'\n', &mut bytes)
            .map_err(|source| OcrDataError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        if read == 0 {
            break;
        }
        if bytes.len() as u64 > MAX_LINE_BYTES {
            return Err(format(
                line,
                format!("longer than {MAX_LINE_BYTES} bytes, the longest line this reader takes"),
            ));
        }
        total += read as u64;
        if total > MAX_TEXT_BYTES {
            return Err(format(
                line,
                format!("the text passes {MAX_TEXT_BYTES} bytes, the most this reader takes"),
            ));
        }
        last_line = line;
        if bytes.last() == Some(&b'\n') {
            bytes.pop();
        }
        if bytes.last() == Some(&b'\r') {
            bytes.pop();
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            format(
                line,
                format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to() + 1),
            )
        })?;
        if text.trim().is_empty() {
            continue;
        }
        let row = parse_row(&text).map_err(|p| format(line, p))?;
        match open {
            Some((id, next_id, word_id, position, fold)) => {
                if row.id != next_id {
                    return Err(format(line, format!("word {word_id} does not chain: the letter with id {id} names next_id {next_id}, but this line has id {}", row.id)));
                }
                if row.word_id != word_id || row.position != position + 1 || row.fold != fold {
                    return Err(format(line, format!(
                        "word {word_id} does not chain: expected word_id {word_id}, position {}, fold {fold}; found word_id {}, position {}, fold {}",
                        position + 1, row.word_id, row.position, row.fold
                    )));
                }
                let word = words.last_mut().expect("an open word");
                word.letters.push(row.letter);
                word.images.push(row.image);
            }
            None => {
                if row.position != 1 {
                    return Err(format(
                        line,
                        format!(
                            "field `position` is {} at the start of word {}, expected 1",
                            row.position, row.word_id
                        ),
                    ));
                }
                words.push(Word {
                    fold: row.fold,
                    letters: vec![row.letter],
                    images: vec![row.image],
                });
            }
        }
        open = (row.next_id != -1).then_some((
            row.id,
            row.next_id,
            row.word_id,
            row.position,
            row.fold,
        ));
    }
    if let Some((id, next_id, word_id, _, _)) = open {
        return Err(format(last_line, format!("word {word_id} is cut off: the letter with id {id} names next_id {next_id}, but the file ends")));
    }
    if words.is_empty() {
        return Err(OcrDataError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(Letters { words })
}

impl Letters {
    /// Letters in all words.
    pub fn letter_count(&self) -> usize {
        self.words.iter().map(|w| w.letters.len()).sum()
    }
}
