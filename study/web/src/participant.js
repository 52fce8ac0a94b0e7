// The participant id page, before the experiment starts (the trial orders are seeded by the
// id): letters, digits, - and _; where the kit's server runs, an id that already has a results
// file is refused.

export const ID_PATTERN = /^[A-Za-z0-9_-]{1,64}$/;

export function askParticipant(container, initial = "", api = "api/participant") {
  return new Promise((resolve) => {
    const clean = String(initial).replace(/[^A-Za-z0-9_-]/g, "");
    container.innerHTML = `
      <form class="pid-form" autocomplete="off">
        <h2>Depth perception study</h2>
        <label>Participant id <input id="pid" name="participant" required value="${clean}"></label>
        <button id="pid-start" type="submit">Start</button>
        <p class="pid-error" id="pid-error"></p>
      </form>`;
    const form = container.querySelector("form");
    const input = container.querySelector("#pid");
    const error = container.querySelector("#pid-error");
    input.focus();
    form.addEventListener("submit", async (ev) => {
      ev.preventDefault();
      const id = input.value.trim();
      if (!ID_PATTERN.test(id)) {
        error.textContent = "Use 1-64 letters, digits, - or _.";
        return;
      }
      try {
        const r = await fetch(`${api}?id=${encodeURIComponent(id)}`, { cache: "no-store" });
        if (r.ok) {
          const j = await r.json();
          if (j.exists) {
            error.textContent = `Participant ${id} already has results (${j.file}); choose another id.`;
            return;
          }
        }
      } catch (e) {
        /* no server (a plain file server): nothing to check against */
      }
      container.innerHTML = "";
      resolve(id);
    });
  });
}
