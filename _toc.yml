format: jb-book
root: book/intro
parts:
  - caption: The model
    chapters:
      - file: book/model
      - file: book/validation
      - file: book/calibration
      - file: book/sensitivity
  - caption: Controllers
    chapters:
      - file: book/bangbang
      - file: book/pid
      - file: book/mpc1
      - file: book/qlearning
      - file: book/mpc2
  - caption: Results
    chapters:
      - file: book/results
      - file: book/robustness
      - file: book/farmer
      - file: book/conclusions
  - caption: Explorer
    chapters:
      - file: book/explorer
  - caption: Assumptions and deviations
    chapters:
      - file: book/assumptions
      - file: book/authors_code
  - caption: References
    chapters:
      - file: book/references
      - file: book/glossary
  - caption: Run it yourself
    chapters:
      - file: book/run
  # The build's own record (run times, versions): an appendix, not a chapter of the book
  - caption: Appendix
    chapters:
      - file: book/status
