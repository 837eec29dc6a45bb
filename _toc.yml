format: jb-book
root: book/index
parts:
  - caption: Foundations
    chapters:
      - file: book/fractional
      - file: book/carlson
      - file: book/shaping
      - file: book/routh
      - file: book/explorers
  - caption: Case studies
    chapters:
      - file: book/dc_motor
      - file: book/dead_time
  - caption: Beyond the paper
    chapters:
      - file: book/single_stage
      - file: book/comparison
  - caption: Checking the paper
    chapters:
      - file: book/ledger
  - caption: Teaching
    chapters:
      - file: book/lecturer
  - caption: Reference
    chapters:
      - file: book/api
      - file: book/bibliography
