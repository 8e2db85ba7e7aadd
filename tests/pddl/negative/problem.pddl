; hall -d1- office: d1 is closed. hall -d2- lab: d2 is locked, its key k2 is in box kb in
; the office. The robot starts in the hall and must reach the lab:
; (open d1 hall) (go hall d1) (go d1 office) (take k2 kb office) (go office d1) (go d1 hall)
; (unlock d2 k2 hall) (go hall d2) (go d2 lab).
(define (problem locked-lab)
  (:domain doors)
  (:objects hall office lab - place d1 d2 - door k2 - key kb - keybox)
  (:init (robot-at hall)
         (nav hall d1) (nav d1 hall) (nav d1 office) (nav office d1)
         (nav hall d2) (nav d2 hall) (nav d2 lab) (nav lab d2)
         (closed d1) (closed d2) (locked d2)
         (at kb office) (in k2 kb) (opens k2 d2))
  (:goal (robot-at lab)))
