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
        # one page per module, generated from the package: `python book/_ext/fotools_modmap.py`
        # writes them; the build and tests/test_api.py check that this list has them all
        sections:
          - file: book/api/loops
          - file: book/api/report
          - file: book/api/response
          - file: book/api/fractional
          - file: book/api/bodeideal
          - file: book/api/approximations
          - file: book/api/carlson
          - file: book/api/firstorder
          - file: book/api/oustaloup
          - file: book/api/realisation
          - file: book/api/routh
          - file: book/api/stability
          - file: book/api/matignon
          - file: book/api/timeresponse
          - file: book/api/simulate
          - file: book/api/isodamping
          - file: book/api/shapers
          - file: book/api/alphasearch
          - file: book/api/design
          - file: book/api/fopid
          - file: book/api/plants
          - file: book/api/controllers
          - file: book/api/widgets
          - file: book/api/paper
          - file: book/api/paper_cases
          - file: book/api/paper_robustness
          - file: book/api/paper_ledger
          - file: book/api/paper_exercises
          - file: book/api/paper_book
      - file: book/bibliography
