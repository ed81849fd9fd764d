; foresight's restaurant domain (costs from the authors' restaurant planner, reference.md):
; move = grid path length between access poses, pick 100, place 100, fill at the fountain
; 1000, refill from a water jar at the same place 50, pour 200, drain 50, make-coffee 50,
; wash 200, make-fruit-bowl 100, apply-spread 100. Containers are unbounded. Only liquids
; (water, coffee) are poured, from one fillable item into another.
(define (domain restaurant)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
  (:types
    location item contents - object
    container - location)
  (:constants water coffee fruit spread - contents)
  (:predicates
    (robot-at ?l - location)
    (at ?i - item ?c - container)
    (holding ?i - item)
    (hand-free)
    (allowed ?i - item ?c - container)
    (dirty ?i - item)
    (filled ?i - item ?x - contents)
    (empty ?i - item)
    (liquid ?x - contents)
    ; static properties of items
    (washable ?i - item)
    (fillable ?i - item)
    (jar ?i - item)
    (servable ?i - item)
    (bowl ?i - item)
    (knife ?i - item)
    (fruit ?i - item)
    (bread ?i - item)
    (spread-item ?i - item)
    (grinds ?i - item)
    ; static properties of containers
    (fountain ?c - container)
    (coffee-machine ?c - container)
    (dishwasher ?c - container)
    (prep-surface ?c - container))
  (:functions
    (distance ?from ?to - location) - number
    (total-cost) - number)

  (:action move
    :parameters (?from ?to - location)
    :precondition (and (robot-at ?from) (not (= ?from ?to)))
    :effect (and (not (robot-at ?from)) (robot-at ?to)
                 (increase (total-cost) (distance ?from ?to))))

  (:action pick
    :parameters (?i - item ?c - container)
    :precondition (and (robot-at ?c) (at ?i ?c) (hand-free))
    :effect (and (not (at ?i ?c)) (holding ?i) (not (hand-free)) (increase (total-cost) 100)))

  (:action place
    :parameters (?i - item ?c - container)
    :precondition (and (robot-at ?c) (holding ?i) (allowed ?i ?c))
    :effect (and (at ?i ?c) (not (holding ?i)) (hand-free) (increase (total-cost) 100)))

  (:action fill
    :parameters (?i - item ?c - container)
    :precondition (and (robot-at ?c) (fountain ?c) (holding ?i) (fillable ?i)
                       (not (dirty ?i)) (empty ?i))
    :effect (and (filled ?i water) (not (empty ?i)) (increase (total-cost) 1000)))

  (:action refill
    :parameters (?i ?j - item ?c - container)
    :precondition (and (robot-at ?c) (holding ?i) (fillable ?i) (not (jar ?i))
                       (not (dirty ?i)) (empty ?i)
                       (jar ?j) (at ?j ?c) (filled ?j water))
    :effect (and (filled ?i water) (not (empty ?i)) (increase (total-cost) 50)))

  (:action pour
    :parameters (?i ?j - item ?c - container ?x - contents)
    :precondition (and (robot-at ?c) (holding ?i) (fillable ?i) (liquid ?x) (filled ?i ?x)
                       (not (= ?i ?j)) (at ?j ?c) (fillable ?j) (empty ?j) (not (dirty ?j)))
    :effect (and (filled ?j ?x) (not (empty ?j)) (not (filled ?i ?x)) (empty ?i)
                 (increase (total-cost) 200)))

  (:action drain
    :parameters (?i - item ?c - container ?x - contents)
    :precondition (and (robot-at ?c) (fountain ?c) (holding ?i) (filled ?i ?x))
    :effect (and (not (filled ?i ?x)) (empty ?i) (increase (total-cost) 50)))

  (:action make-coffee
    :parameters (?c - container ?cup ?jar ?g - item)
    :precondition (and (robot-at ?c) (coffee-machine ?c)
                       (at ?cup ?c) (servable ?cup) (not (dirty ?cup)) (empty ?cup)
                       (jar ?jar) (at ?jar ?c) (filled ?jar water)
                       (grinds ?g) (at ?g ?c))
    :effect (and (filled ?cup coffee) (not (empty ?cup)) (dirty ?cup)
                 (not (filled ?jar water)) (empty ?jar)
                 (increase (total-cost) 50)))

  (:action wash
    :parameters (?i - item ?c - container)
    :precondition (and (robot-at ?c) (dishwasher ?c) (at ?i ?c) (washable ?i) (dirty ?i) (empty ?i))
    :effect (and (not (dirty ?i)) (increase (total-cost) 200)))

  (:action make-fruit-bowl
    :parameters (?c - container ?k ?a ?b - item)
    :precondition (and (robot-at ?c) (prep-surface ?c)
                       (holding ?k) (knife ?k) (not (dirty ?k))
                       (fruit ?a) (at ?a ?c)
                       (bowl ?b) (at ?b ?c) (not (dirty ?b)) (empty ?b))
    :effect (and (filled ?b fruit) (not (empty ?b)) (dirty ?k) (dirty ?b)
                 (increase (total-cost) 100)))

  (:action apply-spread
    :parameters (?c - container ?k ?s ?br - item)
    :precondition (and (robot-at ?c) (prep-surface ?c)
                       (holding ?k) (knife ?k) (not (dirty ?k))
                       (spread-item ?s) (at ?s ?c)
                       (bread ?br) (at ?br ?c) (empty ?br))
    :effect (and (filled ?br spread) (not (empty ?br)) (dirty ?k)
                 (increase (total-cost) 100))))
