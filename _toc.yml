format: jb-book
root: book/index
parts:
  - caption: Foundations
    numbered: true
    chapters:
      - file: book/fractional
      - file: book/carlson
      - file: book/shaping
      - file: book/routh
  - caption: Case studies
    numbered: true
    chapters:
      - file: book/dc_motor
      - file: book/dead_time
      - file: book/explorers
  - caption: Beyond the paper
    numbered: true
    chapters:
      - file: book/single_stage
      - file: book/comparison
      - file: book/approximation
      - file: book/alternatives
  - caption: Checking the paper
    numbered: true
    chapters:
      - file: book/ledger
  - caption: Teaching
    chapters:
      - file: book/lecturer
  - caption: Reference
    chapters:
      - file: book/api
      - file: book/bibliography
